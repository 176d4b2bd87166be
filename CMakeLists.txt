cmake_minimum_required(VERSION 3.22)
project(awquad VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Tests, and warnings as errors, only when awquad is the top-level project (not when another
# project adds it with add_subdirectory or FetchContent).
option(AWQUAD_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(AWQUAD_BUILD_BENCHMARKS "Build Google Benchmark micro-benchmarks" OFF)
option(AWQUAD_BUILD_FUZZERS "Build libFuzzer targets (clang)" OFF)
option(AWQUAD_WERROR "Treat warnings as errors on project code" ${PROJECT_IS_TOP_LEVEL})

include(GNUInstallDirs)
# Run-time data (plotly.min.js, scenarios, studies), found by the binary as ../share/awquad.
set(AWQUAD_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/awquad)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)

# Warnings for project code only (not third-party headers).
add_library(awquad_warnings INTERFACE)
target_compile_options(awquad_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 false positive in std::string concatenation at -O2+ (GCC bug 105329)
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(AWQUAD_WERROR)
  target_compile_options(awquad_warnings INTERFACE -Werror)
endif()
# Code generation of project code. -fno-math-errno: no libm function here is read through errno,
# so GCC may treat sin, cos, atan2, sqrt ... as pure (merging sin(x) and cos(x) into one sincos,
# computing a repeated call once, inlining sqrt without its errno branch). The values are those
# of the same libm calls: outputs are bit-identical (docs/performance.md). Baseline x86-64
# code generation stays (no -march): bit-identical shards across CPUs.
target_compile_options(awquad_warnings INTERFACE -fno-math-errno)

# The one version number (project(VERSION) above), as a header every library can include.
configure_file(src/awquad/version.hpp.in ${PROJECT_BINARY_DIR}/generated/awquad/version.hpp @ONLY)

# awquad_add_library(<name> SOURCES ... DEPS ...) -> target awquad_<name>, alias awquad::<name>
function(awquad_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(awquad_${name} STATIC ${A_SOURCES})
  add_library(awquad::${name} ALIAS awquad_${name})
  target_include_directories(awquad_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
  target_link_libraries(awquad_${name} PUBLIC ${A_DEPS} PRIVATE $<BUILD_INTERFACE:awquad_warnings>)
  set_target_properties(awquad_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS awquad_${name} EXPORT awquadTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# The Python module `awquad` (python/, docs/python.md): pybind11 (Debian's pybind11-dev) for
# Debian's /usr/bin/python3 when it exists (a pyenv or venv python3 on PATH lacks Debian's numpy,
# pytest, dask). ON by default when both are found, except in sanitizer builds (an instrumented
# module cannot be imported by an uninstrumented interpreter). The module links the static
# libraries, so they are then compiled as position-independent code.
if(EXISTS /usr/bin/python3 AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the awquad module and its tests")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(AWQUAD_PYTHON_DEFAULT OFF)
if(PROJECT_IS_TOP_LEVEL AND Python3_FOUND AND pybind11_FOUND AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(AWQUAD_PYTHON_DEFAULT ON)
endif()
option(AWQUAD_BUILD_PYTHON "Build the Python module awquad (pybind11)" ${AWQUAD_PYTHON_DEFAULT})
if(AWQUAD_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "AWQUAD_BUILD_PYTHON needs pybind11 and the Python headers "
                        "(Debian: pybind11-dev python3-dev; scripts/install-deps.sh)")
  endif()
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  set(AWQUAD_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
  set(AWQUAD_PYTHON_INSTALL_DIR
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
      CACHE STRING "Where cmake --install puts the Python package awquad, relative to the prefix")
endif()

# Dependencies point one way, in this order: each library may use only those before it.  Only io/plot/report know file formats.
set(AWQUAD_LIBS math model actuation control guidance world linear design sim io plot report run study app)
set(AWQUAD_SKIP_LIBS "" CACHE STRING "Developer aid: libraries to leave out of the build")
list(REMOVE_ITEM AWQUAD_LIBS ${AWQUAD_SKIP_LIBS})
foreach(lib IN LISTS AWQUAD_LIBS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/awquad/${lib}/CMakeLists.txt)
    add_subdirectory(src/awquad/${lib})
  endif()
endforeach()

if(AWQUAD_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- cmake --install: the binary, the libraries with their headers, the CMake package, the data.
install(DIRECTORY src/awquad DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/awquad/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/awquad)
install(FILES ${AWQUAD_PLOTLY_JS} DESTINATION ${AWQUAD_INSTALL_DATADIR} OPTIONAL)
install(DIRECTORY scenarios studies DESTINATION ${AWQUAD_INSTALL_DATADIR} FILES_MATCHING PATTERN "*.toml")
set(AWQUAD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/awquad)
install(EXPORT awquadTargets NAMESPACE awquad:: DESTINATION ${AWQUAD_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/awquadConfig.cmake.in ${PROJECT_BINARY_DIR}/awquadConfig.cmake
  INSTALL_DESTINATION ${AWQUAD_CMAKE_DIR} PATH_VARS AWQUAD_INSTALL_DATADIR)
# 0.x: a minor version may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/awquadConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/awquadConfig.cmake ${PROJECT_BINARY_DIR}/awquadConfigVersion.cmake
  DESTINATION ${AWQUAD_CMAKE_DIR})

if(AWQUAD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
# The worked example of a user's controller (examples/cascaded_pid), with its test.
option(AWQUAD_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
if(AWQUAD_BUILD_EXAMPLES AND TARGET awquad_cli)
  add_subdirectory(examples/cascaded_pid)
endif()
if(AWQUAD_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(AWQUAD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
