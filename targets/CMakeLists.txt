# Firmware tests: the generated controller cross-compiled for Cortex-M4F and Cortex-M0+ with the
# toolchain files here, run under QEMU on vectors whose results were computed on the host
# (ctest: firmware_m4f_<controller>, firmware_m0plus_<controller>). README.md here gives the
# figures they print.
if(NOT EMPCC_BUILD_TESTS)
  return()
endif()
find_program(EMPCC_ARM_GCC arm-none-eabi-gcc)
find_program(EMPCC_ARM_SIZE arm-none-eabi-size)
find_program(EMPCC_ARM_OBJDUMP arm-none-eabi-objdump)
find_program(EMPCC_QEMU_ARM qemu-system-arm)
if(NOT EMPCC_ARM_GCC OR NOT EMPCC_ARM_SIZE OR NOT EMPCC_ARM_OBJDUMP OR NOT EMPCC_QEMU_ARM)
  message(STATUS "arm-none-eabi-gcc or qemu-system-arm not found: firmware tests skipped "
                 "(apt-get install gcc-arm-none-eabi qemu-system-arm)")
  return()
endif()
include(ExternalProject)

# One firmware test per controller and target. Each controller (prefix fw) gets its own
# directory ${CMAKE_CURRENT_BINARY_DIR}/<name>/ with
#   controller/   empcc generate's output
#   vectors/      fw_vectors.h, the expected results computed on the host
#   m4f/, m0plus/ the firmware builds
# and the ctest tests firmware_m4f_<name>, firmware_m0plus_<name>.

# One firmware for a controller and a target: its own CMake project configured with the target's
# toolchain file, as a firmware engineer would build the controller. ctest prints the controller
# object's sizes, bounds its stack and runs the firmware; the test fails on any mismatch and when
# a stack figure exceeds the one the generated header states for the target (its
# FW_MPC_STACK_BYTES_<stack_name>).
function(empcc_firmware_test name target toolchain stack_name machine)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(bin ${dir}/${target})
  ExternalProject_Add(firmware_${target}_${name}
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/firmware
    PREFIX ${dir}/${target}-prefix
    BINARY_DIR ${bin}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/${toolchain}.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel -DCONTROLLER_DIR=${dir}/controller
               -DVECTORS_DIR=${dir}/vectors -DMACHINE=${machine}
    BUILD_ALWAYS ON  # its own build decides what is out of date
    INSTALL_COMMAND ""
    DEPENDS fw_inputs_${name})
  add_test(NAME firmware_${target}_${name}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_firmware.sh ${EMPCC_ARM_SIZE} ${EMPCC_ARM_OBJDUMP}
            ${stack_name} ${bin} ${dir}/controller/fw_mpc.h ${EMPCC_QEMU_ARM} -M ${machine} ${ARGN})
  set_tests_properties(firmware_${target}_${name} PROPERTIES TIMEOUT 300)
endfunction()

# A controller under test: generated from config with --real real (float or q31), its vectors, and
# its firmware for the targets named (m4f, m0plus).
function(empcc_firmware_config name config real)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(ctl ${dir}/controller)
  set(ctl_files ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h ${ctl}/fw_mpc_config.h ${ctl}/empcc_pwa.h
                ${ctl}/CMakeLists.txt)
  add_custom_command(OUTPUT ${ctl_files}
    COMMAND $<TARGET_FILE:empcc> generate ${config} -o ${ctl} --prefix fw --real ${real} -q
    DEPENDS empcc ${config}
    COMMENT "empcc generate fw (${real}) of ${name} for the firmware tests")

  # The expected results, computed on the host with the same sources (make_vectors.c includes
  # fw_mpc.c to read its tables, hence one program per controller).
  add_executable(fw_make_vectors_${name} make_vectors.c ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h)
  set_source_files_properties(${ctl}/fw_mpc.c PROPERTIES HEADER_FILE_ONLY ON)
  target_include_directories(fw_make_vectors_${name} PRIVATE ${ctl})
  target_compile_options(fw_make_vectors_${name} PRIVATE -Wall -Wextra -Werror -pedantic
                         -ffp-contract=off)
  target_link_libraries(fw_make_vectors_${name} PRIVATE glpk m)
  set(vectors_dir ${dir}/vectors)
  add_custom_command(OUTPUT ${vectors_dir}/fw_vectors.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${vectors_dir}
    COMMAND fw_make_vectors_${name} ${vectors_dir}/fw_vectors.h
    DEPENDS fw_make_vectors_${name}
    COMMENT "firmware test vectors of ${name}")
  add_custom_target(fw_inputs_${name} DEPENDS ${vectors_dir}/fw_vectors.h ${ctl_files})

  if("m4f" IN_LIST ARGN)
    empcc_firmware_test(${name} m4f cortex-m4f CORTEX_M4F mps2-an386)
  endif()
  # ARMv6-M as the M0+ (QEMU has no Cortex-M0+ core); its 256 KB of flash hold the tables.
  if("m0plus" IN_LIST ARGN)
    empcc_firmware_test(${name} m0plus cortex-m0plus CORTEX_M0PLUS lm3s6965evb -cpu cortex-m0)
  endif()
endfunction()

# The reduced crane of the generated-C tests (979 regions, 281 laws, a 6,950-node half tree).
empcc_firmware_config(c5_vel10 ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json float m4f m0plus)
# The same in fixed point, for the M0+ (no FPU), and on the M4F (its code and stack figures).
empcc_firmware_config(c5_vel10_q31 ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json q31 m0plus m4f)
# The shipped configuration: the paper's crane, c = 50 in 5 blocks, velocity limit on steps 1-10.
empcc_firmware_config(paper_blocked ${PROJECT_SOURCE_DIR}/examples/paper_crane_blocked.json float m4f m0plus)
