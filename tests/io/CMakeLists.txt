awquad_add_test(io SOURCES test_scenario_file.cpp test_output_stage.cpp DEPS awquad::io)
