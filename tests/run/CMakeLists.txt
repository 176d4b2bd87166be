awquad_add_test(run SOURCES test_run.cpp DEPS awquad::run)
