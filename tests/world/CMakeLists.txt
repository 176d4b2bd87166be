awquad_add_test(world SOURCES test_world.cpp test_disturbances.cpp test_course.cpp test_ray_batch.cpp DEPS awquad::world)
