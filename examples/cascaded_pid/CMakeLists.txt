# The cascaded-PID example as a consumer builds it: in awquad's own tree (add_subdirectory
# from the top level) or as a project of its own against an installed awquad
# (cmake -S examples/cascaded_pid -B build-example -DCMAKE_PREFIX_PATH=<awquad prefix>).
cmake_minimum_required(VERSION 3.22)
project(awquad_cascaded_pid LANGUAGES CXX)
if(NOT TARGET awquad::cli)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(awquad 0.1 REQUIRED CONFIG)
endif()
add_library(cascaded_pid_controller STATIC cascaded_pid_controller.cpp)
target_include_directories(cascaded_pid_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cascaded_pid_controller PUBLIC awquad::control)
add_executable(awquad_cascaded_pid main.cpp)
target_link_libraries(awquad_cascaded_pid PRIVATE cascaded_pid_controller awquad::cli)
if(TARGET awquad_warnings)
  target_link_libraries(cascaded_pid_controller PRIVATE awquad_warnings)
  target_link_libraries(awquad_cascaded_pid PRIVATE awquad_warnings)
endif()
if(BUILD_TESTING OR AWQUAD_BUILD_TESTS)
  add_test(NAME Example.CascadedPidFliesThePaperScenario
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:awquad_cascaded_pid>
                   -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/cascaded_pid.toml
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/check -P ${CMAKE_CURRENT_SOURCE_DIR}/check.cmake)
  set_tests_properties(Example.CascadedPidFliesThePaperScenario PROPERTIES LABELS example TIMEOUT 120)
endif()
