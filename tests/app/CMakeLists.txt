awquad_add_test(app SOURCES test_cli.cpp test_input_cli.cpp test_trust.cpp test_report_trust.cpp test_resources.cpp DEPS awquad::run)
add_dependencies(test_app awquad)
target_compile_definitions(test_app PRIVATE AWQUAD_BIN="$<TARGET_FILE:awquad>"
                                            AWQUAD_BAD_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios")
# Progress on a terminal only (a pseudo-terminal from util-linux `script`).
add_test(NAME Cli.ProgressOnlyOnATerminal
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/progress_tty.sh $<TARGET_FILE:awquad> ${CMAKE_CURRENT_BINARY_DIR}/progress_work)
set_tests_properties(Cli.ProgressOnlyOnATerminal PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS app)
