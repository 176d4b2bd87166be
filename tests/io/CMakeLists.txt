awquad_add_test(io SOURCES test_scenario_file.cpp test_output_stage.cpp test_docs.cpp test_trace_files.cpp test_input_robustness.cpp test_escape.cpp test_parts.cpp DEPS awquad::io)
