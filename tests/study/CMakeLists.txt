awquad_add_test(study SOURCES test_study.cpp test_studies.cpp test_course.cpp test_course_vary.cpp test_stats.cpp DEPS awquad::study)
# The shipped-study tests run the awquad binary exactly as documented (at a tiny size).
if(TARGET awquad)
  add_dependencies(test_study awquad)
  target_compile_definitions(test_study PRIVATE AWQUAD_BIN="$<TARGET_FILE:awquad>")
endif()
