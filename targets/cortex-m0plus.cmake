# CMake toolchain file: Cortex-M0+ (ARMv6-M, no FPU: float arithmetic in libgcc's soft-float).
#   cmake -S <firmware> -B <build> -DCMAKE_TOOLCHAIN_FILE=<empcc>/targets/cortex-m0plus.cmake
set(EMPCC_CPU_FLAGS "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
