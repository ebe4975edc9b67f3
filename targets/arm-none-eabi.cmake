# Common part of the Cortex-M toolchain files cortex-m4f.cmake and cortex-m0plus.cmake, which set
# EMPCC_CPU_FLAGS and include this: Debian's arm-none-eabi-gcc, bare metal, and the flags the
# generated controller is tested with (targets/README.md).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)

# Check the compiler by compiling only: linking needs a startup and a linker script of the board.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# -ffp-contract=off: no fused multiply-add, so that u0 is rounded exactly as on the host, where
# empcc checks the controller (the QEMU test finds the two bit-identical).
set(CMAKE_C_FLAGS_INIT "${EMPCC_CPU_FLAGS} -Os -std=c99 -ffp-contract=off -Wall -Wextra -Werror -pedantic")
set(CMAKE_ASM_FLAGS_INIT "${EMPCC_CPU_FLAGS}")
# -Os in every build type: Release and RelWithDebInfo would otherwise append -O3 or -O2.
set(CMAKE_C_FLAGS_RELEASE "-DNDEBUG" CACHE STRING "C flags of Release builds (-Os from the toolchain)")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-g -DNDEBUG" CACHE STRING "C flags of RelWithDebInfo builds (-Os from the toolchain)")
