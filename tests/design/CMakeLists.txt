awquad_add_test(design SOURCES test_design.cpp test_mraw.cpp test_regional.cpp DEPS awquad::design)
