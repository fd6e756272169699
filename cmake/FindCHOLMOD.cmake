# FindCHOLMOD
# -----------
# SuiteSparse's CHOLMOD (Debian: libsuitesparse-dev), the sparse Cholesky
# factorisation the static routes use through Eigen's CholmodSupport.
#
# Defines the imported target CHOLMOD::CHOLMOD (headers as SYSTEM includes)
# and CHOLMOD_FOUND, CHOLMOD_VERSION, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARY.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY NAMES cholmod)

# The version: cholmod_core.h up to SuiteSparse 5, cholmod.h from 7.
set(_cholmod_version_lines "")
foreach(_header cholmod_core.h cholmod.h)
  if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/${_header}")
    file(STRINGS "${CHOLMOD_INCLUDE_DIR}/${_header}" _lines
         REGEX "^#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION[ \t]+[0-9]+")
    list(APPEND _cholmod_version_lines ${_lines})
  endif()
endforeach()
if(_cholmod_version_lines)
  foreach(_part MAIN SUB SUBSUB)
    string(REGEX REPLACE ".*#define CHOLMOD_${_part}_VERSION[ \t]+([0-9]+).*" "\\1" _cholmod_${_part}
           "${_cholmod_version_lines}")
  endforeach()
  set(CHOLMOD_VERSION "${_cholmod_MAIN}.${_cholmod_SUB}.${_cholmod_SUBSUB}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND AND NOT TARGET CHOLMOD::CHOLMOD)
  add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY)
