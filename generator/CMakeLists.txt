# The host library: one translation unit per pipeline stage. CGAL, Ipopt and Boost headers
# stay inside the few .cpp files that need them (they are slow to compile).
# templates/ and runtime_c/ as string literals in the library (see src/embedded_files.hpp).
set(EMPCC_EMBEDDED templates/mpc.h.in templates/mpc.c.in templates/mpc_config.h.in templates/example_main.c.in
    templates/CMakeLists.txt.in templates/host_shim.c.in runtime_c/empcc_pwa.h)
set(embedded "// Written by CMake from templates/ and runtime_c/: do not edit.\n#include \"embedded_files.hpp\"\n")
string(APPEND embedded "#include \"empcc/error.hpp\"\n#include <map>\nnamespace empcc {\n")
string(APPEND embedded "const std::string& embedded_file(const std::string& path) {\n")
string(APPEND embedded "    static const std::map<std::string, std::string> files = {\n")
foreach(f IN LISTS EMPCC_EMBEDDED)
  file(READ ${PROJECT_SOURCE_DIR}/${f} text)
  string(APPEND embedded "        {\"${f}\", R\"empcc_embedded(${text})empcc_embedded\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${f})
endforeach()
string(APPEND embedded "    };\n    const auto it = files.find(path);\n")
string(APPEND embedded "    if (it == files.end()) throw NumericalError(\"not embedded: \" + path);\n    return it->second;\n}\n}  // namespace empcc\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp.new "${embedded}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp.new ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp COPYONLY)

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
  src/emit.cpp src/render.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp
  src/gnuplot.cpp src/plot.cpp
  src/alpha.cpp
  src/sim.cpp src/zv.cpp src/scenario.cpp
  src/native.cpp src/verify.cpp
)
target_include_directories(empcc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(empcc_core PRIVATE EMPCC_VERSION="${PROJECT_VERSION}")
target_compile_options(empcc_core PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc_core
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL Boost::boost PkgConfig::IPOPT Threads::Threads glpk ${CMAKE_DL_LIBS})

add_executable(empcc cli/main.cpp)
target_compile_options(empcc PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc PRIVATE empcc_core CLI11::CLI11)
set_target_properties(empcc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
