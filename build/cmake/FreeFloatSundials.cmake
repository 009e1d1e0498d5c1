# Provides the imported target FreeFloat::cvode: CVODE with its serial vector and dense
# matrix/linear solver, as static archives, so that every FMU links it in (DESIGN §9).
# Search order: SUNDIALS_ROOT (environment or cache), the lean unpacked copy in .deps/sundials
# made by build/setup.sh, then the system.
include_guard(GLOBAL)

set(_ff_sundials_hints)
if(DEFINED SUNDIALS_ROOT)
  list(APPEND _ff_sundials_hints "${SUNDIALS_ROOT}")
elseif(DEFINED ENV{SUNDIALS_ROOT})
  list(APPEND _ff_sundials_hints "$ENV{SUNDIALS_ROOT}")
endif()
list(APPEND _ff_sundials_hints "${CMAKE_SOURCE_DIR}/.deps/sundials/usr" "/usr/local" "/usr")

find_path(FF_CVODE_INCLUDE_DIR cvode/cvode.h
  HINTS ${_ff_sundials_hints} PATH_SUFFIXES include NO_DEFAULT_PATH)
set(_ff_libdirs lib lib64 lib/x86_64-linux-gnu)
foreach(_lib cvode nvecserial sunmatrixdense sunlinsoldense)
  string(TOUPPER ${_lib} _LIB)
  find_library(FF_SUNDIALS_${_LIB}_LIBRARY NAMES libsundials_${_lib}.a
    HINTS ${_ff_sundials_hints} PATH_SUFFIXES ${_ff_libdirs} NO_DEFAULT_PATH)
  if(NOT FF_SUNDIALS_${_LIB}_LIBRARY)
    message(FATAL_ERROR "FreeFloat: static libsundials_${_lib}.a not found (searched "
      "${_ff_sundials_hints}). Run build/setup.sh or set SUNDIALS_ROOT to a SUNDIALS >= 6 "
      "install that has static libraries.")
  endif()
  list(APPEND _ff_sundials_libs ${FF_SUNDIALS_${_LIB}_LIBRARY})
endforeach()
if(NOT FF_CVODE_INCLUDE_DIR)
  message(FATAL_ERROR "FreeFloat: cvode/cvode.h not found (searched ${_ff_sundials_hints}). "
    "Run build/setup.sh or set SUNDIALS_ROOT.")
endif()

add_library(FreeFloat::cvode INTERFACE IMPORTED GLOBAL)
target_include_directories(FreeFloat::cvode SYSTEM INTERFACE ${FF_CVODE_INCLUDE_DIR})
# The archives reference each other; a link group resolves the order.
target_link_libraries(FreeFloat::cvode INTERFACE
  "-Wl,--start-group" ${_ff_sundials_libs} "-Wl,--end-group" m)
message(STATUS "FreeFloat: CVODE from ${FF_CVODE_INCLUDE_DIR}")
