include(Catch)

add_executable(empcc_tests
  test_main.cpp
  test_config.cpp
  test_model.cpp
  test_predict.cpp
  test_qp.cpp
  test_dual_qp.cpp
  test_mpqp.cpp
  test_merge_tree.cpp
  test_alpha.cpp
  test_sim.cpp
)
target_compile_options(empcc_tests PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc_tests PRIVATE empcc_core Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(empcc_tests PRIVATE
  EMPCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EMPCC_BINARY="$<TARGET_FILE:empcc>")
catch_discover_tests(empcc_tests)

# The command-line contract (exit codes, messages), run on the built binary.
add_test(NAME cli_contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.sh $<TARGET_FILE:empcc> ${PROJECT_SOURCE_DIR})
