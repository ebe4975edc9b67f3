# The test firmware, a project of its own built with one of the toolchain files
# (../cortex-m4f.cmake, ../cortex-m0plus.cmake); ../CMakeLists.txt configures it with
#   CONTROLLER_DIR  the generated controller (prefix fw), built by its own generated CMakeLists.txt
#   VECTORS_DIR     fw_vectors.h, written on the host by ../make_vectors.c
#   MACHINE         the QEMU machine, which names the linker script
cmake_minimum_required(VERSION 3.18)
project(empcc_firmware C)

add_subdirectory(${CONTROLLER_DIR} controller)
# The controller's frame (controller/CMakeFiles/fw_mpc.dir/fw_mpc.c.su), which run_firmware.sh
# compares with the one it reads from the disassembly.
target_compile_options(fw_mpc PRIVATE -fstack-usage)

add_executable(firmware startup.c test.c)
set_target_properties(firmware PROPERTIES SUFFIX .elf
  LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${MACHINE}.ld;${CMAKE_CURRENT_SOURCE_DIR}/sections.ld")
target_include_directories(firmware PRIVATE ${VECTORS_DIR})
# No C library: libgcc only, for soft-float and the divisions.
target_compile_options(firmware PRIVATE -ffreestanding)
target_link_options(firmware PRIVATE -nostdlib -T${CMAKE_CURRENT_SOURCE_DIR}/${MACHINE}.ld
  -L${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(firmware PRIVATE fw_mpc gcc)
