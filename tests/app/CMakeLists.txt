awquad_add_test(app SOURCES test_cli.cpp test_input_cli.cpp test_trust.cpp DEPS awquad::io)
add_dependencies(test_app awquad)
target_compile_definitions(test_app PRIVATE AWQUAD_BIN="$<TARGET_FILE:awquad>"
                                            AWQUAD_BAD_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios")
