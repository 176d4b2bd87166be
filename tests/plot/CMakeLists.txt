awquad_add_test(plot SOURCES test_plot.cpp DEPS awquad::plot)
target_compile_definitions(test_plot PRIVATE AWQUAD_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/out")
