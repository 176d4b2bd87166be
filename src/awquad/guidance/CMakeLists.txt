awquad_add_library(guidance SOURCES guidance.cpp command_shaping.cpp grid_planner.cpp DEPS awquad::math)
