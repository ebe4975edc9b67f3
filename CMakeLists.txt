cmake_minimum_required(VERSION 3.18)
project(empcc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(CGAL REQUIRED)
find_package(Boost 1.71 REQUIRED)  # header-only: Boost.Multiprecision (kkt_precise.cpp)
find_package(Threads REQUIRED)
# The engine's exact arithmetic (CGAL's Gmpzf, GMP) allocates many small temporaries: with
# jemalloc the crane's c = 50 in 5 blocks explores in 2/3 of the time and c = 10 peaks at 2/3
# of the memory (docs/results.md). Linked into the executables (empcc, benches, tests), not
# the sanitizer builds; without it they use the system malloc.
find_library(EMPCC_JEMALLOC jemalloc)
add_library(empcc_malloc INTERFACE)
if(EMPCC_JEMALLOC)
  target_link_libraries(empcc_malloc INTERFACE ${EMPCC_JEMALLOC})
else()
  message(STATUS "jemalloc not found: the executables use the system malloc (the engine is slower)")
endif()

add_subdirectory(generator)

option(EMPCC_BUILD_TESTS "Build the Catch2 test suite" ON)
if(EMPCC_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(targets)
add_subdirectory(bench)
