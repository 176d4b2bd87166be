# The HDF5 trace read back with h5py (Debian python3-h5py), compared bit for bit with trace.csv.
# The interpreter: the first of python3 on PATH and /usr/bin/python3 that has h5py (a pyenv or
# venv python3 on PATH may not have Debian's h5py); the test is skipped (77) when none has.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(AWQUAD_H5PY_PYTHON ${Python3_EXECUTABLE})
foreach(py ${Python3_EXECUTABLE} /usr/bin/python3)
  if(EXISTS ${py})
    execute_process(COMMAND ${py} -c "import h5py" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(AWQUAD_H5PY_PYTHON ${py})
      break()
    endif()
  endif()
endforeach()
add_test(NAME trace_hdf5_h5py_roundtrip
         COMMAND ${AWQUAD_H5PY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/h5_roundtrip.py
                 $<TARGET_FILE:awquad> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(trace_hdf5_h5py_roundtrip PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS io)
