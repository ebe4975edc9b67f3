# Benchmarks, never run by ctest. bench_lp and bench_mpqp are built on request only
# (`cmake --build build --target bench_lp`); bench_online_vs_explicit is one small file and is
# built with everything (bench/callgrind_online_vs_explicit.sh drives it). The LP libraries of
# bench_lp are optional: each one found is compiled in, the others skipped.
#   Debian: libglpk-dev coinor-libclp-dev libcdd-dev (CGAL comes with the project)
find_library(EMPCC_GLPK_LIB glpk)
find_path(EMPCC_GLPK_INC glpk.h)
pkg_check_modules(EMPCC_CLP IMPORTED_TARGET clp)
find_library(EMPCC_CDDGMP_LIB cddgmp)
find_path(EMPCC_CDD_INC cddlib/cdd.h)
find_library(EMPCC_GMPXX_LIB gmpxx)
find_library(EMPCC_GMP_LIB gmp)

add_executable(bench_lp EXCLUDE_FROM_ALL
  bench_lp.cpp regions.cpp redundancy.cpp lp.cpp lp_glpk.cpp lp_clp.cpp lp_cdd.cpp lp_cgal.cpp lp_dense.cpp)
target_compile_options(bench_lp PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(bench_lp PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(bench_lp PRIVATE EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_lp PRIVATE empcc_tools CGAL::CGAL ${EMPCC_GMPXX_LIB} ${EMPCC_GMP_LIB})
set_target_properties(bench_lp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(EMPCC_GLPK_LIB AND EMPCC_GLPK_INC)
  target_compile_definitions(bench_lp PRIVATE EMPCC_BENCH_HAVE_GLPK)
  target_include_directories(bench_lp PRIVATE ${EMPCC_GLPK_INC})
  target_link_libraries(bench_lp PRIVATE ${EMPCC_GLPK_LIB})
else()
  message(STATUS "bench_lp: GLPK not found (libglpk-dev), skipped")
endif()
if(EMPCC_CLP_FOUND)
  target_compile_definitions(bench_lp PRIVATE EMPCC_BENCH_HAVE_CLP)
  target_link_libraries(bench_lp PRIVATE PkgConfig::EMPCC_CLP)
else()
  message(STATUS "bench_lp: Clp not found (coinor-libclp-dev), skipped")
endif()
# libcddgmp alone carries both arithmetics (dd_* in GMP, ddf_* in double); cddlib.pc also
# lists libcdd, whose double dd_* symbols would clash, so it is not used.
if(EMPCC_CDDGMP_LIB AND EMPCC_CDD_INC)
  target_compile_definitions(bench_lp PRIVATE EMPCC_BENCH_HAVE_CDD)
  target_include_directories(bench_lp PRIVATE ${EMPCC_CDD_INC})
  target_link_libraries(bench_lp PRIVATE ${EMPCC_CDDGMP_LIB})
else()
  message(STATUS "bench_lp: cddlib not found (libcdd-dev), skipped")
endif()

add_executable(bench_mpqp EXCLUDE_FROM_ALL bench_mpqp.cpp)
target_compile_options(bench_mpqp PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_mpqp PRIVATE EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_mpqp PRIVATE empcc_tools empcc_malloc)
set_target_properties(bench_mpqp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_online_vs_explicit bench_online_vs_explicit.cpp)
target_compile_options(bench_online_vs_explicit PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(bench_online_vs_explicit PRIVATE empcc_tools)
set_target_properties(bench_online_vs_explicit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_explore EXCLUDE_FROM_ALL bench_explore.cpp)
target_compile_options(bench_explore PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_explore PRIVATE EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_explore PRIVATE empcc_explore empcc_malloc)
set_target_properties(bench_explore PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_reference_slices EXCLUDE_FROM_ALL bench_reference_slices.cpp)
target_compile_options(bench_reference_slices PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(bench_reference_slices PRIVATE empcc_tools empcc_malloc)
set_target_properties(bench_reference_slices PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_family EXCLUDE_FROM_ALL bench_family.cpp)
target_compile_options(bench_family PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(bench_family PRIVATE empcc_tools)
set_target_properties(bench_family PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_lattice EXCLUDE_FROM_ALL bench_lattice.cpp)
target_compile_options(bench_lattice PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(bench_lattice PRIVATE empcc_tools)
set_target_properties(bench_lattice PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
