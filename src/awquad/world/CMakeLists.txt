awquad_add_library(world SOURCES obstacle.cpp ray_batch.cpp world.cpp range_sensor.cpp turbulence.cpp gusts.cpp noise.cpp course.cpp DEPS awquad::math awquad::model)
# The batched ray tests vectorise (SSE2 at baseline x86-64): sqrt without errno (no value
# changes) and, with GCC, the loop vectoriser's dynamic cost model, in this file only (clang,
# used by the fuzzing build, has no -fvect-cost-model).
set_source_files_properties(ray_batch.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-ftree-vectorize;$<$<CXX_COMPILER_ID:GNU>:-fvect-cost-model=dynamic>")
