include(Catch)

# The tests of the layers up to the engine (and the crane QP they solve), which the sanitizer
# build below runs too.
set(EMPCC_ENGINE_TESTS test_main.cpp test_qp.cpp test_dual_qp.cpp test_lp.cpp test_mpqp.cpp)
add_executable(empcc_tests
  ${EMPCC_ENGINE_TESTS}
  test_config.cpp
  test_model.cpp
  test_predict.cpp
  test_merge_tree.cpp
  test_lattice.cpp
  test_lattice_runtime.cpp
  test_generated_c.cpp
  test_alpha.cpp
  test_sim.cpp
  test_hoist.cpp
  test_family_schedule.cpp
  test_hoist_runs.cpp
  test_zv_scenario.cpp
  test_verify.cpp
  test_verify_family.cpp
  test_runtime.cpp
  test_tolerances.cpp
  test_explore.cpp
  test_untrusted_controller.cpp
  test_hostile_files.cpp
  test_untrusted_partition.cpp
  test_hostile_text.cpp
  test_tools.cpp
  test_family_emit.cpp
)
target_compile_options(empcc_tests PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc_tests PRIVATE empcc_tools empcc_explore Catch2::Catch2 nlohmann_json::nlohmann_json empcc_malloc)
# Tests write only into their build directory: scratch/ here (tests/support/scratch.hpp; the
# shell tests get it as TMPDIR).
set(EMPCC_TEST_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${EMPCC_TEST_SCRATCH})
target_compile_definitions(empcc_tests PRIVATE
  EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EMPCC_BINARY="$<TARGET_FILE:empcc>" EMPCC_TEST_SCRATCH="${EMPCC_TEST_SCRATCH}")
target_include_directories(empcc_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime_c)
catch_discover_tests(empcc_tests PROPERTIES ENVIRONMENT "TMPDIR=${EMPCC_TEST_SCRATCH}")

# The edit-test loop, `ctest -L quick` (well under 2 minutes on 2 cores): the unit tests of the
# readers, the model, the runtime, the tolerances, the reference QP and LPs, the untrusted
# inputs, and the trust checks and simulation assembly of tools/ on small lab rigs (by file,
# Catch's -# tags), and the layering check. The whole suite runs them again.
add_test(NAME quick_unit COMMAND empcc_tests "-#"
  "[#test_config],[#test_model],[#test_hoist],[#test_family_schedule],[#test_predict],[#test_runtime],[#test_lattice_runtime],[#test_tolerances],[#test_lp],[#test_qp],[#test_hostile_text],[#test_hostile_files],[#test_untrusted_controller],[#test_tools],[#test_family_emit]")
set_tests_properties(quick_unit PROPERTIES LABELS quick)

# The command-line contract (exit codes, messages), run on the built binary.
add_test(NAME cli_contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.sh $<TARGET_FILE:empcc> ${PROJECT_SOURCE_DIR})

# Generated controllers, compiled with the strict flags a firmware build uses and linked into
# the tests as a user links them: a small crane (c = 5, velocity limit on steps 1-10) in float
# (prefix tf), double (td) and fixed point (tq), the same with w1 only the operator's values
# (to, float), and the blocked crane of the simulation tests (sb, float); all of them as trees
# (--tables tree), and the small crane's tables as a lattice too (lf, ld, lq: --tables lattice).
set(EMPCC_GEN_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/data/crane_c5_vel10.json)
set(EMPCC_OP_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/data/crane_c5_vel10_operator.json)
set(EMPCC_SIM_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/data/crane_b5_vel10.json)
foreach(variant IN ITEMS tf:float:GEN:tree td:double:GEN:tree tq:q31:GEN:tree to:float:OP:tree sb:float:SIM:tree
                         lf:float:GEN:lattice ld:double:GEN:lattice lq:q31:GEN:lattice)
  string(REPLACE ":" ";" parts ${variant})
  list(GET parts 0 prefix)
  list(GET parts 1 real)
  list(GET parts 2 config)
  list(GET parts 3 tables)
  set(config ${EMPCC_${config}_CONFIG})
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/generated_${prefix})
  add_custom_command(
    OUTPUT ${dir}/${prefix}_mpc.c ${dir}/${prefix}_mpc.h ${dir}/${prefix}_mpc_config.h ${dir}/empcc_pwa.h
    COMMAND $<TARGET_FILE:empcc> generate ${config} -o ${dir} --prefix ${prefix} --real ${real} --tables ${tables} -q > ${dir}.txt
    DEPENDS empcc ${config}
    COMMENT "empcc generate ${prefix} (${real}, ${tables})")
  list(APPEND EMPCC_GENERATED_C ${dir}/${prefix}_mpc.c)
  list(APPEND EMPCC_GENERATED_DIRS ${dir})
endforeach()
# A rope-length family (the lab rig with a hoist, prefix fam): its members' count is the
# generator's choice, so the family's config header stands for the output.
set(EMPCC_FAMILY_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/data/lab_rig_hoist.json)
set(EMPCC_FAMILY_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated_fam)
add_custom_command(
  OUTPUT ${EMPCC_FAMILY_DIR}/fam_mpc_config.h
  COMMAND $<TARGET_FILE:empcc> generate ${EMPCC_FAMILY_CONFIG} -o ${EMPCC_FAMILY_DIR} --prefix fam --flash-budget 24000 -q > ${EMPCC_FAMILY_DIR}.txt
  DEPENDS empcc ${EMPCC_FAMILY_CONFIG}
  COMMENT "empcc generate fam (a rope-length family)")
add_custom_target(generated_family DEPENDS ${EMPCC_FAMILY_DIR}/fam_mpc_config.h)
add_dependencies(empcc_tests generated_family)
add_library(generated_controllers STATIC ${EMPCC_GENERATED_C})
target_include_directories(generated_controllers PUBLIC ${EMPCC_GENERATED_DIRS})
target_compile_options(generated_controllers PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow)
target_link_libraries(empcc_tests PRIVATE generated_controllers)
target_compile_definitions(empcc_tests PRIVATE EMPCC_GEN_CONFIG="${EMPCC_GEN_CONFIG}" EMPCC_SIM_CONFIG="${EMPCC_SIM_CONFIG}"
  EMPCC_OP_CONFIG="${EMPCC_OP_CONFIG}"
  EMPCC_SIM_CONTROLLER_DIR="${CMAKE_CURRENT_BINARY_DIR}/generated_sb" EMPCC_GENERATED_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  EMPCC_FAMILY_CONFIG="${EMPCC_FAMILY_CONFIG}" EMPCC_FAMILY_DIR="${EMPCC_FAMILY_DIR}")

# empcc verify on the float controllers above against the online QP (20,000 random samples
# instead of the default 100,000 to keep ctest short).
add_test(NAME verify_c5_vel10 COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_GEN_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_tf --samples 20000 -q)
add_test(NAME verify_c5_vel10_q31 COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_GEN_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_tq --samples 20000 -q)
add_test(NAME verify_c5_vel10_operator COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_OP_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_to --samples 20000 -q)
add_test(NAME verify_c5_vel10_lattice COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_GEN_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_lf --samples 20000 -q)
add_test(NAME verify_c5_vel10_lattice_q31 COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_GEN_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_lq --samples 20000 -q)
add_test(NAME verify_b5_vel10 COMMAND $<TARGET_FILE:empcc> verify ${EMPCC_SIM_CONFIG} ${CMAKE_CURRENT_BINARY_DIR}/generated_sb --samples 20000 -q)

# libFuzzer with ASan + UBSan (clang, a build of its own): the five targets of run_fuzz.sh (the
# crane/mpQP reader, the partition reader, the tf and lf controllers, the tq and lq (q31) ones and the
# controller-directory checks), 8 s each.
find_program(EMPCC_CLANGXX clang++)
if(EMPCC_CLANGXX)
  add_test(NAME fuzz_sanitizers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${PROJECT_SOURCE_DIR}
           ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${CMAKE_CURRENT_BINARY_DIR}/generated_tf ${CMAKE_CURRENT_BINARY_DIR}/generated_tq
           ${CMAKE_CURRENT_BINARY_DIR}/generated_lf ${CMAKE_CURRENT_BINARY_DIR}/generated_lq 8)
else()
  message(WARNING "clang++ not found: the fuzz_sanitizers test is not registered (scripts/run.sh installs clang)")
endif()

# The engine tests with ASan + UBSan: a clang build of the project of its own (tests/sanitize in
# the build tree),
# of which only empcc_engine_tests is built.
add_executable(empcc_engine_tests EXCLUDE_FROM_ALL ${EMPCC_ENGINE_TESTS})
target_link_libraries(empcc_engine_tests PRIVATE empcc_engine empcc_crane Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(empcc_engine_tests PRIVATE EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EMPCC_TEST_SCRATCH="${EMPCC_TEST_SCRATCH}")
if(EMPCC_CLANGXX)
  add_test(NAME engine_sanitizers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run_sanitized.sh ${PROJECT_SOURCE_DIR}
           ${CMAKE_CURRENT_BINARY_DIR}/sanitize)
  # The two clang builds are the longest tests: started first, they overlap the rest.
  set_tests_properties(engine_sanitizers PROPERTIES TIMEOUT 900 COST 1000)
  set_tests_properties(fuzz_sanitizers PROPERTIES COST 900)
endif()

# The layers of generator/ include only the layers below them.
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS quick)

# Made-up cranes through generate --flash-budget (a 5 t workshop crane with a 6 m rope and
# Ts = 20 ms, a 20 t crane with a 20 m rope): the cheapest candidates only (bench_explore runs
# the whole search).
add_test(NAME explore_workshop_crane COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/explore_cranes.sh $<TARGET_FILE:empcc> ${PROJECT_SOURCE_DIR} workshop_crane 30)
add_test(NAME explore_long_rope_crane COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/explore_cranes.sh $<TARGET_FILE:empcc> ${PROJECT_SOURCE_DIR} long_rope_crane 30)

# Every test of this directory writes its temporaries (mktemp, the controller sandbox's
# private copies) into the build directory's scratch/.
get_property(empcc_dir_tests DIRECTORY PROPERTY TESTS)
set_property(TEST ${empcc_dir_tests} APPEND PROPERTY ENVIRONMENT "TMPDIR=${EMPCC_TEST_SCRATCH}")

# The tests that take over a minute each on 2 cores (`ctest -L slow`; `ctest -LE slow` leaves
# them out); the README's test command runs every test.
set(empcc_slow_tests cli_contract explore_workshop_crane explore_long_rope_crane)
if(TEST engine_sanitizers)
  list(APPEND empcc_slow_tests engine_sanitizers)
endif()
if(TEST fuzz_sanitizers)
  list(APPEND empcc_slow_tests fuzz_sanitizers)
endif()
set_property(TEST ${empcc_slow_tests} APPEND PROPERTY LABELS slow)

# The operator's console in headless Chromium (tests/browser/console_test.mjs, playwright-core
# from tests/browser's npm ci): the blocked crane's controller as a page, a script played in
# virtual time with key presses and its trace held to simulate --events digit for digit, the
# buttons, the status display, saving and replaying a script, the errors switch against simulate
# --plant, a refused directory, the load time and real-time stepping (serial, so that the
# stepping figures are not another test's); then the lab rig's family on its hoist (lowering and
# raising by keys and buttons, one event per sample, against simulate on the hoisting plant).
# The screenshot is the README's.
set(EMPCC_CONSOLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/browser_console)
set(EMPCC_CONSOLE_CRANE ${PROJECT_SOURCE_DIR}/examples/paper_crane_blocked.json)
add_test(NAME browser_console_setup
  COMMAND sh -c "rm -rf \"$0\" && \"$1\" generate \"$2\" -o \"$0/ctl\" -q --threads 1 && \"$1\" console \"$0/ctl\" -o \"$0/site\" --crane \"$2\" -q && \"$1\" console \"$3\" -o \"$0/hsite\" --crane \"$4\" -q"
          ${EMPCC_CONSOLE_DIR} $<TARGET_FILE:empcc> ${EMPCC_CONSOLE_CRANE} ${EMPCC_FAMILY_DIR} ${EMPCC_FAMILY_CONFIG})
set_tests_properties(browser_console_setup PROPERTIES FIXTURES_SETUP browser_console)
add_test(NAME browser_console COMMAND node ${PROJECT_SOURCE_DIR}/tests/browser/console_test.mjs
  --site ${EMPCC_CONSOLE_DIR}/site --empcc $<TARGET_FILE:empcc> --crane ${EMPCC_CONSOLE_CRANE}
  --controller ${EMPCC_CONSOLE_DIR}/ctl --work ${EMPCC_CONSOLE_DIR}/work
  --plant ${PROJECT_SOURCE_DIR}/examples/paper_crane_errors.json --screenshot ${EMPCC_CONSOLE_DIR}/console.png
  --hoist-site ${EMPCC_CONSOLE_DIR}/hsite --hoist-crane ${EMPCC_FAMILY_CONFIG} --hoist-controller ${EMPCC_FAMILY_DIR})
set_tests_properties(browser_console PROPERTIES FIXTURES_REQUIRED browser_console TIMEOUT 300 RUN_SERIAL TRUE)
