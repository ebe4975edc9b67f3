# libFuzzer targets with AddressSanitizer and UndefinedBehaviorSanitizer (clang only): the
# crane/mpQP reader, the partition reader, an emitted controller and the checks of a controller
# directory. A project of its own,
# configured by run_fuzz.sh with clang, so that the main build keeps its compiler.
#   EMPCC_SOURCE_DIR     the repository
#   EMPCC_CONTROLLER_DIR a generated controller with prefix tf (the tests' generated_tf)
#   EMPCC_Q31_DIR        one in fixed point with prefix tq (the tests' generated_tq)
cmake_minimum_required(VERSION 3.16)
project(empcc_fuzz CXX C)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

set(sanitize -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)
set(gen ${EMPCC_SOURCE_DIR}/generator)
add_library(fuzz_readers STATIC ${gen}/core/problem.cpp ${gen}/crane/crane_file.cpp ${gen}/core/json_input.cpp ${gen}/core/tolerances.cpp ${gen}/core/text.cpp
            ${gen}/engine/partition_read.cpp)
target_include_directories(fuzz_readers PUBLIC ${gen})
target_link_libraries(fuzz_readers PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(fuzz_readers PUBLIC FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)  # no checksum stop
target_compile_options(fuzz_readers PUBLIC -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                       -fno-omit-frame-pointer -g -O1)

# core/text.cpp: the escaping of the values the checks quote in their messages.
add_library(fuzz_controller_checks STATIC ${gen}/tools/controller_dir.cpp ${gen}/core/text.cpp)
target_include_directories(fuzz_controller_checks PUBLIC ${gen})
target_link_libraries(fuzz_controller_checks PUBLIC Eigen3::Eigen)
target_compile_options(fuzz_controller_checks PUBLIC -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                       -fno-omit-frame-pointer -g -O1)
add_executable(fuzz_controller_dir fuzz_controller_dir.cpp)
target_compile_options(fuzz_controller_dir PRIVATE ${sanitize})
target_link_options(fuzz_controller_dir PRIVATE ${sanitize})
target_link_libraries(fuzz_controller_dir PRIVATE fuzz_controller_checks)

foreach(target fuzz_config fuzz_partition)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${sanitize})
  target_link_options(${target} PRIVATE ${sanitize})
  target_link_libraries(${target} PRIVATE fuzz_readers)
endforeach()

add_executable(fuzz_controller_q31 fuzz_controller_q31.cpp ${EMPCC_Q31_DIR}/tq_mpc.c ${EMPCC_LATTICE_Q31_DIR}/lq_mpc.c)
set_source_files_properties(${EMPCC_Q31_DIR}/tq_mpc.c ${EMPCC_LATTICE_Q31_DIR}/lq_mpc.c PROPERTIES COMPILE_OPTIONS "-std=c99;-Wall;-Wextra;-Werror;-pedantic")
target_include_directories(fuzz_controller_q31 PRIVATE ${EMPCC_Q31_DIR} ${EMPCC_LATTICE_Q31_DIR})
target_compile_options(fuzz_controller_q31 PRIVATE ${sanitize})
target_link_options(fuzz_controller_q31 PRIVATE ${sanitize})

add_executable(fuzz_controller fuzz_controller.cpp ${EMPCC_CONTROLLER_DIR}/tf_mpc.c ${EMPCC_LATTICE_DIR}/lf_mpc.c)
set_source_files_properties(${EMPCC_CONTROLLER_DIR}/tf_mpc.c ${EMPCC_LATTICE_DIR}/lf_mpc.c PROPERTIES COMPILE_OPTIONS "-std=c99;-Wall;-Wextra;-Werror;-pedantic")
target_include_directories(fuzz_controller PRIVATE ${EMPCC_CONTROLLER_DIR} ${EMPCC_LATTICE_DIR})
target_compile_options(fuzz_controller PRIVATE ${sanitize})
target_link_options(fuzz_controller PRIVATE ${sanitize})
