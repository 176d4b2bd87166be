# awquad::linear -- linear models of the loop: the plant linearised at a trim (hover, trimmed
# forward flight), the cascaded controller as a discrete-time linear system, their
# interconnection with the rotor-level deadzone, and the saturated loop simulated (the region
# check of a certificate). docs/design.md, "Linear models of the loop".
awquad_add_library(linear SOURCES state_space.cpp plant_model.cpp cascade_model.cpp loop_model.cpp
  DEPS awquad::control awquad::model)
