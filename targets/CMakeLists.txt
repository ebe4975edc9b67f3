# Firmware tests: the generated controller cross-compiled for Cortex-M4F and Cortex-M0+ with the
# toolchain files here, run under QEMU on vectors whose results were computed on the host
# (ctest: firmware_m4f_<controller>, firmware_m0plus_<controller>), and the vectors' depths held to
# the runtime's own plane tests (firmware_vectors_depth_<controller>; vectors_depth_<name> without
# a cross-compiler). README.md here gives the figures they print.
if(NOT EMPCC_BUILD_TESTS)
  return()
endif()

# The vectors of controller name (make_vectors.c), whose generated files ctl_files the caller's
# custom command writes into ${dir}/controller, and the test check_name that holds their recorded
# depths to the plane tests of the runtime's own evaluation (check_vectors.c). ARGN: further files
# make_vectors.c includes (a family's fw_members.h).
function(empcc_vectors name ctl_files check_name)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(ctl ${dir}/controller)
  set(extra ${ARGN})
  # The expected results, computed on the host with the same sources (make_vectors.c includes
  # fw_mpc.c to read its tables, hence one program per controller).
  add_executable(fw_make_vectors_${name} make_vectors.c ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h ${extra})
  set_source_files_properties(${ctl}/fw_mpc.c ${extra} PROPERTIES HEADER_FILE_ONLY ON)
  set(extra_dirs "")
  foreach(f IN LISTS extra)
    get_filename_component(d ${f} DIRECTORY)
    list(APPEND extra_dirs ${d})
  endforeach()
  target_include_directories(fw_make_vectors_${name} PRIVATE ${ctl} ${extra_dirs})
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
  # Every function entry reported (-finstrument-functions): the checker counts the plane tests.
  add_executable(fw_check_vectors_${name} check_vectors.c ${vectors_dir}/fw_vectors.h ${ctl}/fw_mpc.c ${extra})
  target_include_directories(fw_check_vectors_${name} PRIVATE ${ctl} ${vectors_dir} ${extra_dirs})
  target_compile_options(fw_check_vectors_${name} PRIVATE -Wall -Wextra -Werror -pedantic -ffp-contract=off
                         -finstrument-functions)
  add_dependencies(fw_check_vectors_${name} fw_inputs_${name})
  add_test(NAME ${check_name} COMMAND fw_check_vectors_${name})
endfunction()

# The controller name under test, generated (prefix fw) from config with --real real and
# --tables tables into ${CMAKE_CURRENT_BINARY_DIR}/<name>/controller; ctl_files (the caller's)
# its files.
function(empcc_generate_fw name config real tables what)
  set(ctl ${CMAKE_CURRENT_BINARY_DIR}/${name}/controller)
  set(files ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h ${ctl}/fw_mpc_config.h ${ctl}/empcc_pwa.h ${ctl}/CMakeLists.txt)
  add_custom_command(OUTPUT ${files}
    COMMAND $<TARGET_FILE:empcc> generate ${config} -o ${ctl} --prefix fw --real ${real} --tables ${tables} -q
    DEPENDS empcc ${config}
    COMMENT "empcc generate fw (${real}, ${tables}) of ${name} for ${what}")
  set(ctl_files ${files} PARENT_SCOPE)
endfunction()

# A controller generated from config with --real real and --tables tables, and its vectors
# checked (test vectors_depth_<name>), without a firmware: these need no cross-compiler.
function(empcc_vectors_config name config real tables)
  empcc_generate_fw(${name} ${config} ${real} ${tables} "the vectors' check")
  empcc_vectors(${name} "${ctl_files}" vectors_depth_${name})
endfunction()

# The small lab rig with c = 5 (a half tree of depth 20, mirrored at run time), in float and q31;
empcc_vectors_config(lab_rig_c5 ${PROJECT_SOURCE_DIR}/tests/data/lab_rig_c5.json float tree)
empcc_vectors_config(lab_rig_c5_q31 ${PROJECT_SOURCE_DIR}/tests/data/lab_rig_c5.json q31 tree)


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

# The vectors of controller name (empcc_vectors; their check: the test
# firmware_vectors_depth_<name>), then its firmware for the targets named (m4f, m0plus). ARGN:
# further files make_vectors.c includes (a family's fw_members.h) and the targets.
function(empcc_firmware_inputs name ctl_files)
  set(extra ${ARGN})
  list(REMOVE_ITEM extra m4f m0plus)
  empcc_vectors(${name} "${ctl_files}" firmware_vectors_depth_${name} ${extra})
  if("m4f" IN_LIST ARGN)
    empcc_firmware_test(${name} m4f cortex-m4f CORTEX_M4F mps2-an386)
  endif()
  # ARMv6-M as the M0+ (QEMU has no Cortex-M0+ core); its 256 KB of flash hold the tables.
  if("m0plus" IN_LIST ARGN)
    empcc_firmware_test(${name} m0plus cortex-m0plus CORTEX_M0PLUS lm3s6965evb -cpu cortex-m0)
  endif()
endfunction()

# A controller under test: generated from config with --real real (float or q31) and --tables
# tables (tree or lattice), its vectors, and its firmware for the targets named (m4f, m0plus).
function(empcc_firmware_config name config real tables)
  empcc_generate_fw(${name} ${config} ${real} ${tables} "the firmware tests")
  empcc_firmware_inputs(${name} "${ctl_files}" ${ARGN})
endfunction()

# The bound the family's own code and tables must keep (generator/family/family.hpp), for the
# family tests' run_firmware.sh: family_code_bound MEMBERS prints it.
add_executable(fw_family_code_bound family_code_bound.cpp)
target_link_libraries(fw_family_code_bound PRIVATE empcc_family)

# A controller family under test: generated from the hoist file config within flash budget
# bytes (float; the generator chooses its members, so only the family's own files are named),
# its vectors with the rope length varied, and its firmware for the targets named.
function(empcc_firmware_family name config budget)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(ctl ${dir}/controller)
  set(ctl_files ${ctl}/fw_mpc.c ${ctl}/fw_mpc.h ${ctl}/fw_mpc_config.h ${ctl}/empcc_pwa.h
                ${ctl}/CMakeLists.txt)
  add_custom_command(OUTPUT ${ctl_files} ${dir}/host/fw_members.h
    COMMAND $<TARGET_FILE:empcc> generate ${config} -o ${ctl} --prefix fw --flash-budget ${budget} -q
    COMMAND ${CMAKE_COMMAND} -DCONFIG=${ctl}/fw_mpc_config.h -DOUT=${dir}/host/fw_members.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/family_members.cmake
    DEPENDS empcc ${config} family_members.cmake
    COMMENT "empcc generate fw (a family) of ${name} for the firmware tests")
  empcc_firmware_inputs(${name} "${ctl_files}" ${dir}/host/fw_members.h ${ARGN})
  foreach(target m4f m0plus)
    if(TEST firmware_${target}_${name})
      set_tests_properties(firmware_${target}_${name} PROPERTIES
        ENVIRONMENT FW_FAMILY_CODE_BOUND=$<TARGET_FILE:fw_family_code_bound>)
    endif()
  endforeach()
endfunction()

# The reduced crane of the generated-C tests (979 regions, 281 laws, a 6,950-node half tree).
empcc_firmware_config(c5_vel10 ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json float tree m4f m0plus)
# The same in fixed point, for the M0+ (no FPU), and on the M4F (its code and stack figures).
empcc_firmware_config(c5_vel10_q31 ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json q31 tree m0plus m4f)
# The same as lattices (no tree; the same work at every theta): float (M4F) and q31 (both), and the
# lab rig with c = 5, whose lattice tests 32 facets of its feasible set (M4F). Not the soft-float
# M0+: a call takes ~470,000 instructions there, 1,000 vectors ~170 s of the suite (add m0plus
# below to measure it).
empcc_firmware_config(c5_vel10_lattice ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json float lattice m4f)
empcc_firmware_config(c5_vel10_lattice_q31 ${PROJECT_SOURCE_DIR}/tests/data/crane_c5_vel10.json q31 lattice m0plus m4f)
empcc_firmware_config(lab_rig_c5_lattice ${PROJECT_SOURCE_DIR}/tests/data/lab_rig_c5.json float lattice m4f)
empcc_firmware_config(lab_rig_c5_lattice_q31 ${PROJECT_SOURCE_DIR}/tests/data/lab_rig_c5.json q31 lattice m4f)
# The shipped configuration: the paper's crane, c = 50 in 5 blocks, velocity limit on steps 1-10.
empcc_firmware_config(paper_blocked ${PROJECT_SOURCE_DIR}/examples/paper_crane_blocked.json float tree m4f m0plus)
# A family: the lab rig with a hoist, 0.3 to 1.2 m, blending its members (the generator's choice).
empcc_firmware_family(lab_rig_hoist ${PROJECT_SOURCE_DIR}/tests/data/lab_rig_hoist.json 24000 m4f m0plus)
# The hoist families of issue 34's benchmark (the paper crane, examples/paper_crane_hoist.json,
# and the 20 t crane, tests/data/hoist_20t_crane.json, one 64 KiB budget each), for the figures
# of its worst case (cmake -DEMPCC_FIRMWARE_HOIST_BENCH=ON, then ctest -R "firmware_m4f_.*hoist"
# -V): off by default, their generation takes ~5 minutes each.
option(EMPCC_FIRMWARE_HOIST_BENCH "firmware tests of the benchmark cranes' hoist families (slow to generate)" OFF)
if(EMPCC_FIRMWARE_HOIST_BENCH)
  empcc_firmware_family(paper_crane_hoist ${PROJECT_SOURCE_DIR}/examples/paper_crane_hoist.json 65536 m4f m0plus)
  empcc_firmware_family(hoist_20t_crane ${PROJECT_SOURCE_DIR}/tests/data/hoist_20t_crane.json 65536 m4f m0plus)
endif()
