awquad_add_library(guidance SOURCES guidance.cpp grid_planner.cpp DEPS awquad::math)
