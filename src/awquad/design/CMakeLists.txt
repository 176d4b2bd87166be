# awquad::design_conditions -- the sector conditions (16)/(34) and the online conditions of
# Remarks 1-2 in closed form. No LMI layer, no SDP solver: the simulation core links this only.
# awquad::design -- LMI layer, SDPA backend, the paper's design LMIs (21)/(40) and the online
# conditions posed as SDPs (cross-check). See docs/design.md.
awquad_add_library(design_conditions SOURCES conditions.cpp DEPS awquad::math)

#
# SDPA (Debian package libsdpa-dev) ships no CMake config: find the static library and the header
# here. Its link line is SDPA_LIBS in /usr/share/sdpa/make.inc. The SDPA headers are included by
# sdpa_backend.cpp only (PRIVATE, SYSTEM), so no other library or test sees them.
find_path(AWQUAD_SDPA_INCLUDE_DIR NAMES sdpa_call.h PATHS /usr/include /usr/local/include)
find_library(AWQUAD_SDPA_LIBRARY NAMES libsdpa.a sdpa PATHS /usr/lib /usr/local/lib)
if(NOT AWQUAD_SDPA_INCLUDE_DIR OR NOT AWQUAD_SDPA_LIBRARY)
  message(FATAL_ERROR
    "awquad::design needs the SDPA callable library (header sdpa_call.h, library libsdpa.a), "
    "found include dir '${AWQUAD_SDPA_INCLUDE_DIR}', library '${AWQUAD_SDPA_LIBRARY}'. "
    "On Debian/Ubuntu: apt-get install libsdpa-dev (see scripts/install-deps.sh).")
endif()

# The libraries SDPA itself needs (MUMPS sequential, SCOTCH, LAPACK/BLAS). The Fortran runtime
# (gfortran, quadmath) lives in the compiler's own directory, which the linker searches anyway,
# so it is passed by name.
set(AWQUAD_SDPA_DEP_NAMES dmumps_seq mumps_common_seq mpiseq_seq pord_seq scotch esmumps lapack blas)
set(AWQUAD_SDPA_DEPS "")
foreach(dep IN LISTS AWQUAD_SDPA_DEP_NAMES)
  find_library(AWQUAD_SDPA_DEP_${dep} NAMES ${dep})
  if(NOT AWQUAD_SDPA_DEP_${dep})
    message(FATAL_ERROR
      "awquad::design: library '${dep}' needed to link SDPA was not found "
      "(Debian: libmumps-seq-dev, libscotch-dev, liblapack-dev, libblas-dev; all pulled in by "
      "libsdpa-dev).")
  endif()
  list(APPEND AWQUAD_SDPA_DEPS ${AWQUAD_SDPA_DEP_${dep}})
endforeach()
list(APPEND AWQUAD_SDPA_DEPS gfortran quadmath)
find_package(Threads REQUIRED)

awquad_add_library(design
  SOURCES lmi.cpp sdpa_backend.cpp paper_lmis.cpp sector.cpp mraw_lmi.cpp regional.cpp regional_loop.cpp
  DEPS awquad::design_conditions awquad::linear ${AWQUAD_SDPA_LIBRARY} ${AWQUAD_SDPA_DEPS} Threads::Threads)
target_include_directories(awquad_design SYSTEM PRIVATE ${AWQUAD_SDPA_INCLUDE_DIR})
