awquad_add_library(cli SOURCES commands.cpp modules.cpp report_commands.cpp study_commands.cpp usage.cpp DEPS awquad::io awquad::report awquad::study CLI11::CLI11)
add_executable(awquad main.cpp)
target_link_libraries(awquad PRIVATE awquad::cli awquad_warnings)
