# The installed package as a user meets it:
#   1. cmake --install BUILD_DIR --prefix WORK/prefix
#   2. configure, build and run the consumer project against it (find_package(awquad));
#   3. the installed awquad prints its version and finds its data (plotly.min.js) beside itself.
# usage: cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK=... -DVERSION=... -DCXX=...
#        [-DCXX_FLAGS=...] [-DLINKER_FLAGS=...] -P run.cmake
foreach(v BUILD_DIR SOURCE_DIR WORK VERSION CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run.cmake: -D${v}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${err}\n${out}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/prefix)
foreach(f bin/awquad lib/cmake/awquad/awquadConfig.cmake lib/cmake/awquad/awquadConfigVersion.cmake
          include/awquad/version.hpp include/awquad/sim/closed_loop.hpp share/awquad/scenarios/paper.toml)
  if(NOT EXISTS ${WORK}/prefix/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

run("configure the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK}/build -G Ninja
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${WORK}/prefix
    # The package's flags (e.g. the asan-ubsan preset's -fsanitize=...): its static libraries
    # link only into a program built the same way.
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
run("build the consumer" ${CMAKE_COMMAND} --build ${WORK}/build)
run("run the consumer" ${WORK}/build/consumer)
if(NOT last_output MATCHES "\"control_steps\": 1001")
  message(FATAL_ERROR "the consumer's run is not 1 s of the paper case:\n${last_output}")
endif()

run("awquad --version" ${WORK}/prefix/bin/awquad --version)
if(NOT last_output STREQUAL "awquad ${VERSION}\n")
  message(FATAL_ERROR "awquad --version printed \"${last_output}\", expected \"awquad ${VERSION}\"")
endif()

# Data found relative to the binary: report.html inlines plotly.min.js from PREFIX/share/awquad
# (when the build had it; AWQUAD_* overrides cleared).
if(EXISTS ${WORK}/prefix/share/awquad/plotly.min.js)
  run("the installed awquad's report" ${CMAKE_COMMAND} -E env --unset=AWQUAD_DATA_DIR --unset=AWQUAD_PLOTLY_JS
      ${WORK}/prefix/bin/awquad paper -q --set simulation.duration=0.5 --out ${WORK}/paper)
  if(NOT EXISTS ${WORK}/paper/report.html)
    message(FATAL_ERROR "the installed awquad wrote no report.html (plotly.min.js not found?)")
  endif()
else()
  message(WARNING "plotly.min.js was not installed (not found at configure time): data lookup untested")
endif()
file(REMOVE_RECURSE ${WORK})
message(STATUS "install consumer: OK")
