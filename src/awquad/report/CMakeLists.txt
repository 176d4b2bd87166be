# awquad::report: gnuplot figures, report.html (plotly.js inlined), driven by the CLI.
# plotly.min.js is read at run time from awquad's data directory (io::data_dir(): share/awquad
# beside the binary's directory; $AWQUAD_PLOTLY_JS or $AWQUAD_DATA_DIR override it). It is
# installed there by `cmake --install`, and copied there in the build tree (the build mirrors
# the installed layout) by the awquad executable's target (src/awquad/app/CMakeLists.txt).
set(AWQUAD_PLOTLY_JS "${PROJECT_SOURCE_DIR}/third_party/node_modules/plotly.js-dist-min/plotly.min.js"
    CACHE FILEPATH "plotly.min.js (npm plotly.js-dist-min), installed into share/awquad and inlined into report.html")
if(NOT EXISTS "${AWQUAD_PLOTLY_JS}")
  message(STATUS "awquad: ${AWQUAD_PLOTLY_JS} not found: report.html needs it at run time "
                 "(./scripts/install-deps.sh runs npm ci in third_party/)")
endif()
awquad_add_library(report SOURCES report.cpp figures.cpp figure_parts.cpp fig2_trajectories.cpp fig3_5_rotors.cpp
  fig6_7_tracking.cpp timelines.cpp html.cpp geometry.cpp playback.cpp video.cpp tool_log.cpp DEPS awquad::io awquad::plot)
