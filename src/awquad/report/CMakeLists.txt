# awquad::report: gnuplot figures, report.html (plotly.js inlined), driven by the CLI.
set(AWQUAD_PLOTLY_JS "${PROJECT_SOURCE_DIR}/third_party/node_modules/plotly.js-dist-min/plotly.min.js"
    CACHE FILEPATH "plotly.min.js (npm plotly.js-dist-min) inlined into report.html; $AWQUAD_PLOTLY_JS overrides it at run time")
if(NOT EXISTS "${AWQUAD_PLOTLY_JS}")
  message(STATUS "awquad: ${AWQUAD_PLOTLY_JS} not found: report.html needs it at run time "
                 "(./scripts/install-deps.sh runs npm ci in third_party/)")
endif()
awquad_add_library(report SOURCES report.cpp figures.cpp html.cpp geometry.cpp DEPS awquad::io)
target_compile_definitions(awquad_report PRIVATE
  AWQUAD_VERSION="${PROJECT_VERSION}" AWQUAD_PLOTLY_JS="${AWQUAD_PLOTLY_JS}")
