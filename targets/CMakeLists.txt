# Firmware tests: the generated controller cross-compiled for Cortex-M4F and Cortex-M0+ with the
# toolchain files here, run under QEMU on vectors whose results were computed on the host
# (ctest: firmware_m4f, firmware_m0plus). README.md here gives the figures they print.
if(NOT EMPCC_BUILD_TESTS)
  return()
endif()
find_program(EMPCC_ARM_GCC arm-none-eabi-gcc)
find_program(EMPCC_ARM_SIZE arm-none-eabi-size)
find_program(EMPCC_QEMU_ARM qemu-system-arm)
if(NOT EMPCC_ARM_GCC OR NOT EMPCC_ARM_SIZE OR NOT EMPCC_QEMU_ARM)
  message(STATUS "arm-none-eabi-gcc or qemu-system-arm not found: firmware tests skipped "
                 "(apt-get install gcc-arm-none-eabi qemu-system-arm)")
  return()
endif()
include(ExternalProject)

# The controller under test: the reduced crane of the generated-C tests, in float.
set(config ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json)
set(ctl ${CMAKE_CURRENT_BINARY_DIR}/controller)
set(ctl_files ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h ${ctl}/fw_mpc_config.h ${ctl}/empcc_pwa.h ${ctl}/CMakeLists.txt)
add_custom_command(OUTPUT ${ctl_files}
  COMMAND $<TARGET_FILE:empcc> generate ${config} -o ${ctl} --prefix fw --real float -q
  DEPENDS empcc ${config}
  COMMENT "empcc generate fw (float) for the firmware tests")

# The expected results, computed on the host with the same sources (make_vectors.c includes
# fw_mpc.c to read its tables).
add_executable(fw_make_vectors make_vectors.c ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h)
set_source_files_properties(${ctl}/fw_mpc.c PROPERTIES HEADER_FILE_ONLY ON)
target_include_directories(fw_make_vectors PRIVATE ${ctl})
target_compile_options(fw_make_vectors PRIVATE -Wall -Wextra -Werror -pedantic -ffp-contract=off)
target_link_libraries(fw_make_vectors PRIVATE glpk m)
set(vectors_dir ${CMAKE_CURRENT_BINARY_DIR}/vectors)
add_custom_command(OUTPUT ${vectors_dir}/fw_vectors.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${vectors_dir}
  COMMAND fw_make_vectors ${vectors_dir}/fw_vectors.h
  DEPENDS fw_make_vectors
  COMMENT "firmware test vectors")
add_custom_target(fw_inputs DEPENDS ${vectors_dir}/fw_vectors.h ${ctl_files})

# One firmware per target: its own CMake project configured with the target's toolchain file,
# as a firmware engineer would build the controller. ctest prints the controller object's sizes
# and runs the firmware, which fails on any mismatch.
function(empcc_firmware_test name toolchain machine)
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/${name})
  ExternalProject_Add(firmware_${name}
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/firmware
    BINARY_DIR ${bin}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/${toolchain}.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel -DCONTROLLER_DIR=${ctl} -DVECTORS_DIR=${vectors_dir}
               -DMACHINE=${machine}
    BUILD_ALWAYS ON  # its own build decides what is out of date
    INSTALL_COMMAND ""
    DEPENDS fw_inputs)
  add_test(NAME firmware_${name}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_firmware.sh ${EMPCC_ARM_SIZE}
            ${bin}/controller/libfw_mpc.a ${bin}/firmware.elf ${EMPCC_QEMU_ARM} -M ${machine} ${ARGN})
  set_tests_properties(firmware_${name} PROPERTIES TIMEOUT 300)
endfunction()

empcc_firmware_test(m4f cortex-m4f mps2-an386)
# ARMv6-M as the M0+ (QEMU has no Cortex-M0+ core); 256 KB of flash hold the 141 KB of tables.
empcc_firmware_test(m0plus cortex-m0plus lm3s6965evb -cpu cortex-m0)
