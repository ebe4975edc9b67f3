add_executable(empcc main.cpp common.cpp report.cpp cmd_check.cpp cmd_qp.cpp cmd_alpha.cpp cmd_solve.cpp
                     cmd_generate.cpp cmd_generate_family.cpp cmd_verify.cpp cmd_simulate.cpp cmd_plot.cpp cmd_explore.cpp cmd_console.cpp)
target_compile_options(empcc PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(empcc PRIVATE empcc_tools empcc_explore CLI11::CLI11 empcc_malloc)
set_target_properties(empcc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
