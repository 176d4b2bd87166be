awquad_add_library(sim SOURCES scenario.cpp vary.cpp trace.cpp observers.cpp near_points.cpp closed_loop.cpp DEPS awquad::control awquad::guidance awquad::world awquad::design_conditions)
awquad_add_library(sim_design SOURCES resolve_gains.cpp DEPS awquad::sim awquad::design)
