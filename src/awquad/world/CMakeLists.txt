awquad_add_library(world SOURCES obstacle.cpp world.cpp range_sensor.cpp turbulence.cpp gusts.cpp noise.cpp course.cpp DEPS awquad::math awquad::model)
