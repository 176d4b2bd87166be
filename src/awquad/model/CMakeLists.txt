awquad_add_library(model SOURCES vehicle_params.cpp rigid_body.cpp rotor_dynamics.cpp rotor_faults.cpp aerodynamics.cpp DEPS awquad::math)
