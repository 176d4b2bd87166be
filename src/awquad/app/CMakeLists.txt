awquad_add_library(cli SOURCES commands.cpp modules.cpp report_commands.cpp study_commands.cpp usage.cpp DEPS awquad::io awquad::report awquad::run awquad::study CLI11::CLI11)
add_executable(awquad main.cpp)
target_link_libraries(awquad PRIVATE awquad::cli awquad_warnings)
install(TARGETS awquad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The build tree mirrors the installed layout for the run-time data (io::data_dir(): share/awquad
# beside the binary's directory), so the awquad of the build finds plotly.min.js as an installed
# one does.
# The tests get it as $AWQUAD_DATA_DIR (tests/CMakeLists.txt).
set(AWQUAD_BUILD_DATADIR "${CMAKE_CURRENT_BINARY_DIR}/../share/awquad" CACHE INTERNAL "awquad's data in the build tree")
if(EXISTS "${AWQUAD_PLOTLY_JS}")
  add_custom_command(TARGET awquad POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AWQUAD_BUILD_DATADIR}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${AWQUAD_PLOTLY_JS} ${AWQUAD_BUILD_DATADIR}/plotly.min.js
    VERBATIM)
endif()
