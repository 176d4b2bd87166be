awquad_add_test(io SOURCES test_scenario_file.cpp test_output_stage.cpp test_docs.cpp DEPS awquad::io)
