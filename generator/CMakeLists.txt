# The host generator, one folder and one static library per layer of the pipeline. Each
# layer links only the layers below it, so a call against the direction fails to link:
#
#   core       problem files and types, tolerances, errors, small utilities
#   numerics   validated LPs, polytopes, the engine's double QP            -> core
#   reference  the exact online QP (CGAL), the yardstick of every check    -> numerics
#   engine     critical regions, coverage certificate, partition files     -> numerics
#   lookup     first-move laws, same-law merging, point-location tree      -> engine
#   emit       the C controller from templates/ and runtime_c/             -> lookup
#   crane      model, predictions, condensed QP, alpha, simulation, ZV     -> reference
#   pipeline   generate_controller: problem -> partition -> tree -> files  -> crane, emit
#   explore    candidate formulations: size, cost and fidelity to the MPC  -> pipeline
#   family     a controller per rope length, scheduled on the hoist's one  -> explore
#   tools      native loading of a controller, verify, plot                -> pipeline, family
#   cli        the empcc command, argument parsing and printing            -> tools, explore
#
# Includes are written from this folder ("engine/mpqp.hpp"); CGAL, Ipopt and Boost headers
# stay inside the few .cpp files that need them (they are slow to compile).
function(empcc_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(empcc_${name} STATIC ${L_SOURCES})
  target_include_directories(empcc_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(empcc_${name} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(empcc_${name} PUBLIC ${L_DEPS} PRIVATE ${L_PRIVATE_DEPS})
endfunction()

add_subdirectory(core)
add_subdirectory(numerics)
add_subdirectory(reference)
add_subdirectory(engine)
add_subdirectory(lookup)
add_subdirectory(emit)
add_subdirectory(crane)
add_subdirectory(pipeline)
add_subdirectory(explore)
add_subdirectory(family)
add_subdirectory(tools)
add_subdirectory(cli)
