# The example's own acceptance: its CLI flies cascaded_pid.toml (the paper's flight) with the
# cascaded PID controller and the vehicle arrives at the goal without a collision.
# usage: cmake -DEXE=... -DSCENARIO=... -DWORK=... -P check.cmake
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${EXE} run ${SCENARIO} --no-figures -q --out ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "awquad_cascaded_pid run failed (${rc}):\n${err}\n${out}")
endif()
file(READ ${WORK}/summary.json summary)
string(JSON outcome GET "${summary}" cases 0 outcome)
string(JSON clearance GET "${summary}" cases 0 min_clearance_m)
string(JSON arrival GET "${summary}" cases 0 arrival_time_s)
message(STATUS "cascaded_pid: outcome ${outcome}, arrival ${arrival} s, min clearance ${clearance} m")
if(NOT outcome STREQUAL "arrived")
  message(FATAL_ERROR "the cascaded PID controller did not arrive: outcome ${outcome}\n${summary}")
endif()
if(NOT clearance GREATER 0.15)
  message(FATAL_ERROR "min clearance ${clearance} m is within the collision radius 0.15 m")
endif()
# The resolved scenario names the controller and its parameters (round trip).
file(READ ${WORK}/scenario.toml resolved)
if(NOT resolved MATCHES "kind = .cascaded_pid." OR NOT resolved MATCHES "kp_rate = 20")
  message(FATAL_ERROR "the resolved scenario.toml does not name the controller:\n${resolved}")
endif()
# On the paper's own cases the table describes the controller that flew: not "Table I", no
# paper column, no Remark 1/2 figures (the paper controller's), and AWC "no" in case 3 (this
# controller has no AWC loop, whatever the case asks).
file(REMOVE_RECURSE ${WORK}/paper)
execute_process(COMMAND ${EXE} paper --set "controller.kind=\"cascaded_pid\"" --set simulation.duration=4
                        --no-figures -q --out ${WORK}/paper
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "awquad_cascaded_pid paper failed (${rc}):\n${err}\n${out}")
endif()
file(READ ${WORK}/paper/table.md table)
if(table MATCHES "Table I" OR table MATCHES "paper \\[m\\]")
  message(FATAL_ERROR "the table of another controller is titled and compared as the paper's:\n${table}")
endif()
if(NOT table MATCHES "\\| case3_saturation_awc \\| yes \\| clip \\| no \\|")
  message(FATAL_ERROR "case 3's AWC column should be \"no\" (cascaded_pid has no AWC):\n${table}")
endif()
if(NOT table MATCHES "\\| - \\| - \\|\n")
  message(FATAL_ERROR "the Remark 1/2 columns should be \"-\" for another controller:\n${table}")
endif()
