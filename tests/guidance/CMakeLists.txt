awquad_add_test(guidance SOURCES test_guidance.cpp test_command_shaping.cpp test_grid_planner.cpp DEPS awquad::guidance)
# Closed-loop runs of the guidance laws.
awquad_add_test(guidance_runs SOURCES test_guidance_runs.cpp DEPS awquad::sim awquad::io)
