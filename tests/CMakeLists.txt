# awquad_add_test(<name> SOURCES ... DEPS ...): one GoogleTest executable per library.
function(awquad_add_test name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(test_${name} ${A_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${A_DEPS} GTest::gtest_main awquad_warnings)
  target_compile_definitions(test_${name} PRIVATE AWQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/
  # Data (plotly.min.js) from the build tree's share/awquad, as the awquad binary finds it.
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${name} ENVIRONMENT "AWQUAD_DATA_DIR=${AWQUAD_BUILD_DATADIR}")
endfunction()

foreach(lib IN LISTS AWQUAD_LIBS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()

# Tests of the awquad binary and package as a whole (not one library's).
add_subdirectory(trace_hdf5)
add_subdirectory(python)  # the Python module (label "python")

# find_package(awquad) from another project, against a `cmake --install` into a temporary prefix.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DVERSION=${PROJECT_VERSION}
                 -DCXX=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 240 LABELS install)
add_subdirectory(hostile)  # the hostile-scenario corpus of the CLI (label "hostile")
