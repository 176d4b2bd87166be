find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO_FOR_TESTS REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)
awquad_add_test(report SOURCES test_report.cpp test_mat.cpp test_browser.cpp test_support.cpp
  test_paper_column.cpp test_figures.cpp
  DEPS awquad::report PkgConfig::MATIO_FOR_TESTS ZLIB::ZLIB)
set(AWQUAD_CHROMIUM "/usr/bin/chromium" CACHE FILEPATH "Chromium for the report's browser test (skipped when absent)")
set(AWQUAD_NODE_MODULES "${PROJECT_SOURCE_DIR}/third_party/node_modules" CACHE PATH
    "npm packages (playwright-core) for the browser test; installed by scripts/install-deps.sh")
target_compile_definitions(test_report PRIVATE
  AWQUAD_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/out" AWQUAD_CHROMIUM="${AWQUAD_CHROMIUM}"
  AWQUAD_NODE_MODULES="${AWQUAD_NODE_MODULES}")
