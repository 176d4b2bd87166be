# The Python module's tests (pytest, Debian's python3-pytest), one ctest test per file, label
# "python". Without the module (AWQUAD_BUILD_PYTHON=OFF: no pybind11, or a sanitizer build) or
# without pytest they are skipped (exit status 77).
set(AWQUAD_PY_TESTS scenario run step batch env controller allocator guidance design design_regional sweep course interrupt examples
    pip first_use)
foreach(t IN LISTS AWQUAD_PY_TESTS)
  if(AWQUAD_BUILD_PYTHON)
    add_test(NAME python_${t}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py
                     ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
    set_tests_properties(python_${t} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${AWQUAD_PYTHON_BUILD_DIR};AWQUAD_BUILD_DIR=${PROJECT_BINARY_DIR};AWQUAD_BIN=$<TARGET_FILE:awquad>;AWQUAD_DATA_DIR=${AWQUAD_BUILD_DATADIR};MPLBACKEND=Agg"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  else()
    add_test(NAME python_${t} COMMAND sh -c
             "echo 'skipped: the Python module is not built (AWQUAD_BUILD_PYTHON=OFF)'; exit 77")
  endif()
  set_tests_properties(python_${t} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS python)
endforeach()
