# The Python module `awquad` (docs/python.md): the compiled part awquad._core (pybind11) and the
# pure-Python package python/awquad/, assembled in <build>/python so that
# PYTHONPATH=<build>/python imports it; `cmake --install` puts it in
# <prefix>/${AWQUAD_PYTHON_INSTALL_DIR}/awquad.
# NO_EXTRAS: no LTO (a long link on a loaded machine) and no strip; symbols stay hidden.
pybind11_add_module(awquad_python_core MODULE NO_EXTRAS src/module.cpp)
set_target_properties(awquad_python_core PROPERTIES
  OUTPUT_NAME _core CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${AWQUAD_PYTHON_BUILD_DIR}/awquad)
target_link_libraries(awquad_python_core PRIVATE awquad::run awquad::study awquad::sim_batch awquad_warnings)

# The pure-Python files, copied next to _core at build time (edits are picked up by a rebuild).
set(AWQUAD_PY_FILES awquad/__init__.py awquad/env.py)
set(copied "")
foreach(f IN LISTS AWQUAD_PY_FILES)
  add_custom_command(OUTPUT ${AWQUAD_PYTHON_BUILD_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${AWQUAD_PYTHON_BUILD_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND copied ${AWQUAD_PYTHON_BUILD_DIR}/${f})
endforeach()
add_custom_target(awquad_python ALL DEPENDS awquad_python_core ${copied})

install(TARGETS awquad_python_core LIBRARY DESTINATION ${AWQUAD_PYTHON_INSTALL_DIR}/awquad)
install(FILES ${AWQUAD_PY_FILES} DESTINATION ${AWQUAD_PYTHON_INSTALL_DIR}/awquad)
