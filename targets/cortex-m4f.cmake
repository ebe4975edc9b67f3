# CMake toolchain file: Cortex-M4F (single-precision FPv4-SP FPU, hard-float ABI).
#   cmake -S <firmware> -B <build> -DCMAKE_TOOLCHAIN_FILE=<empcc>/targets/cortex-m4f.cmake
set(EMPCC_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
