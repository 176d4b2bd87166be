# ctest script: fails when the link closure of awquad::sim (LIBS, computed at configure time by
# tests/sim/CMakeLists.txt) names the SDP solver or its Fortran/MUMPS stack.
foreach(lib IN LISTS LIBS)
  if(lib MATCHES "sdpa|mumps|gfortran|quadmath|awquad_design$|awquad::design$")
    message(FATAL_ERROR "awquad::sim links '${lib}': the simulation core must not link the SDP solver")
  endif()
endforeach()
message(STATUS "awquad::sim link closure: ${LIBS}")
