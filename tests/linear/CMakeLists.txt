awquad_add_test(linear SOURCES test_linear.cpp DEPS awquad::linear)
