# The hostile-scenario corpus (label "hostile"): every file run by the CLI in its own session.
awquad_add_test(hostile SOURCES test_hostile.cpp DEPS awquad::io)
add_dependencies(test_hostile awquad)
target_compile_definitions(test_hostile PRIVATE AWQUAD_BIN="$<TARGET_FILE:awquad>"
                                                AWQUAD_HOSTILE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
