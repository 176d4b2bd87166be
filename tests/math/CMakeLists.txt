awquad_add_test(math SOURCES test_math.cpp test_params.cpp DEPS awquad::math)
