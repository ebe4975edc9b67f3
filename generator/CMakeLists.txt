# The host library: one translation unit per pipeline stage. CGAL, Ipopt and Boost headers
# stay inside the few .cpp files that need them (they are slow to compile).
add_library(empcc_core STATIC
  src/config.cpp
  src/model.cpp
  src/predict.cpp
  src/qp.cpp
  src/reference_qp.cpp
  src/dual_qp.cpp
  src/mpqp.cpp src/kkt_precise.cpp
  src/lp_glpk.cpp
  src/lp_vertex.cpp
  src/polytope.cpp
  src/lp_cgal.cpp
  src/partition_io.cpp
  src/certify.cpp src/certificate.cpp
  src/merge.cpp src/tree.cpp
  src/alpha.cpp
  src/sim.cpp
)
target_include_directories(empcc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(empcc_core PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc_core
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL Boost::boost PkgConfig::IPOPT Threads::Threads glpk)

add_executable(empcc cli/main.cpp)
target_compile_options(empcc PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc PRIVATE empcc_core CLI11::CLI11)
set_target_properties(empcc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
