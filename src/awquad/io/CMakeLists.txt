# Embed scenarios/paper.toml in the binary as the default scenario, and
# scenarios/paper_pillar.toml (its former single-pillar layout, the scene of `awquad bench`).
set(PAPER_TOML ${PROJECT_SOURCE_DIR}/scenarios/paper.toml)
set(PAPER_PILLAR_TOML ${PROJECT_SOURCE_DIR}/scenarios/paper_pillar.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PAPER_TOML} ${PAPER_PILLAR_TOML})
file(READ ${PAPER_TOML} AWQUAD_PAPER_TOML)
file(READ ${PAPER_PILLAR_TOML} AWQUAD_PAPER_PILLAR_TOML)
configure_file(paper_toml.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/awquad/io/paper_toml.hpp @ONLY)

find_package(PkgConfig REQUIRED)
pkg_check_modules(AWQUAD_MATIO REQUIRED IMPORTED_TARGET matio)
# HDF5 traces (trace_hdf5.cpp): Debian's serial libhdf5 (libhdf5-dev), through its pkg-config file.
pkg_check_modules(AWQUAD_HDF5 REQUIRED IMPORTED_TARGET hdf5)
awquad_add_library(io SOURCES escape.cpp scenario_file.cpp input_file.cpp key_path.cpp memory_budget.cpp disk_budget.cpp outputs.cpp output_stage.cpp data_dir.cpp mat_file.cpp
  trace_files.cpp trace_hdf5.cpp DEPS awquad::sim_design tomlplusplus::tomlplusplus fmt::fmt)
target_include_directories(awquad_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(awquad_io PRIVATE PkgConfig::AWQUAD_MATIO PkgConfig::AWQUAD_HDF5)
