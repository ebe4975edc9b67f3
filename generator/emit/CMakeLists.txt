# templates/ and runtime_c/ become string literals in the library (embedded_files.hpp): the
# generator binary carries the one copy of them.
set(EMPCC_EMBEDDED templates/mpc.h.in templates/mpc.c.in templates/mpc_config.h.in templates/example_main.c.in
    templates/CMakeLists.txt.in templates/host_shim.c.in templates/console_shim.c.in templates/host_runner.c runtime_c/empcc_pwa.h
    templates/family_mpc.h.in templates/family_mpc.c.in templates/family_mpc_config.h.in templates/family_select.c.in
    templates/family_blend.c.in templates/family_example_main.c.in templates/family_CMakeLists.txt.in
    templates/host_family_shim.c.in templates/doc/family_member_line.in templates/doc/family_select.in
    templates/doc/family_blend.in templates/doc/family_horizon.in templates/doc/family_worst_select.in templates/doc/family_worst_blend.in
    templates/doc/symmetry_none.in templates/doc/symmetry_odd.in templates/doc/formulation_own.in
    templates/doc/exactness_float.in templates/doc/near_plane_float.in templates/doc/exactness_q31.in
    templates/doc/fixed_point_formats.in templates/doc/stack_measured.in templates/doc/stack_unmeasured.in
    templates/doc/stack_macros.in templates/doc/code_macros.in templates/doc/flash.in templates/doc/flash_measured.in
    templates/doc/q31_plane_arrays.in templates/doc/float_residues.in templates/doc/reference_mpqp.in
    templates/doc/reference_jog.in templates/doc/alpha_map_line.in templates/doc/alpha_warning.in
    templates/doc/example_mpqp.in templates/doc/example_jog.in templates/doc/parameter_levels.in
    templates/doc/formulation_reduced.in templates/doc/formulation_jog_target.in
    templates/doc/formulation_jog_target_missed.in templates/doc/formulation_fit.in templates/doc/formulation_outside_fit.in
    templates/doc/formulation_own_size.in templates/doc/formulation_own_too_large.in
    templates/doc/formulation_own_too_large_because.in templates/doc/formulation_marker.in
    templates/doc/parameter_line.in templates/doc/code_target_line.in templates/doc/stack_line.in
    templates/doc/stack_line_of_real.in templates/doc/tree_table.in templates/doc/terms_table.in
    templates/doc/tables_tree.in templates/doc/tables_lattice.in templates/doc/tables_choice.in templates/doc/config_tree.in templates/doc/config_lattice.in
    templates/console/index.html templates/console/console.js templates/console/console.css)
set(embedded "// Written by CMake from templates/ and runtime_c/: do not edit.\n#include \"emit/embedded_files.hpp\"\n")
string(APPEND embedded "#include \"core/error.hpp\"\n#include <map>\nnamespace empcc {\n")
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

empcc_layer(emit
  SOURCES emit.cpp flat_tree.cpp real_tables.cpp q31_tables.cpp header_doc.cpp render.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp
  DEPS empcc_lookup)
target_compile_definitions(empcc_emit PRIVATE EMPCC_VERSION="${PROJECT_VERSION}")
# runtime_c/empcc_pwa.h defines the status bits once; the C++ side includes it for them.
target_include_directories(empcc_emit PUBLIC ${PROJECT_SOURCE_DIR}/runtime_c)
