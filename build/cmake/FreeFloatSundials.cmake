# Provides the imported target FreeFloat::cvode: CVODE with its serial vector and dense
# matrix/linear solver, as static archives, so that every FMU links it in (DESIGN §9).
#
# A usable SUNDIALS prefix has include/cvode/cvode.h, a sundials_config.h of version 6.x in
# double precision (the plant integrator uses the 6.x API: realtype, SUNContext_Create(NULL, ..),
# and hands N_Vector data to double*), and the four static archives below in lib, lib64 or
# lib/<multiarch>. Prefixes tried, the first usable one wins:
#   1. SUNDIALS_ROOT (cache, else environment): when given it is the only one, and must be usable;
#   2. an existing install: CMAKE_PREFIX_PATH, /usr/local, /usr;
#   3. the lean unpacked copy in .deps/sundials made by build/setup.sh.
# build/setup.sh applies the same rule to decide whether it has to make that copy.
# The probe runs at every configure (no cached paths), so a changed SUNDIALS_ROOT takes effect.
include_guard(GLOBAL)

set(_ff_sundials_components cvode arkode nvecserial sunmatrixdense sunlinsoldense)

# Sets _ff_problem (empty when usable) and _ff_archives in the caller's scope.
function(_ff_probe_sundials prefix)
  set(_ff_archives "" PARENT_SCOPE)
  set(config "${prefix}/include/sundials/sundials_config.h")
  if(NOT EXISTS "${prefix}/include/cvode/cvode.h" OR NOT EXISTS "${config}")
    set(_ff_problem "no include/cvode/cvode.h and include/sundials/sundials_config.h"
        PARENT_SCOPE)
    return()
  endif()
  file(STRINGS "${config}" major REGEX "^#define SUNDIALS_VERSION_MAJOR ")
  string(REGEX REPLACE "^#define SUNDIALS_VERSION_MAJOR +([0-9]+).*" "\\1" major "${major}")
  if(NOT major STREQUAL "6")
    set(_ff_problem "SUNDIALS major version '${major}', 6 needed" PARENT_SCOPE)
    return()
  endif()
  file(STRINGS "${config}" double REGEX "^#define SUNDIALS_DOUBLE_PRECISION 1")
  if(NOT double)
    set(_ff_problem "not built in double precision" PARENT_SCOPE)
    return()
  endif()
  set(archives)
  foreach(lib IN LISTS _ff_sundials_components)
    set(found)
    foreach(dir lib lib64 "lib/${CMAKE_LIBRARY_ARCHITECTURE}")
      if(NOT found AND EXISTS "${prefix}/${dir}/libsundials_${lib}.a")
        set(found "${prefix}/${dir}/libsundials_${lib}.a")
      endif()
    endforeach()
    if(NOT found)
      set(_ff_problem "no static libsundials_${lib}.a" PARENT_SCOPE)
      return()
    endif()
    list(APPEND archives "${found}")
  endforeach()
  set(_ff_problem "" PARENT_SCOPE)
  set(_ff_archives "${archives}" PARENT_SCOPE)
endfunction()

if(DEFINED SUNDIALS_ROOT)
  set(_ff_candidates "${SUNDIALS_ROOT}")
elseif(DEFINED ENV{SUNDIALS_ROOT} AND NOT "$ENV{SUNDIALS_ROOT}" STREQUAL "")
  set(_ff_candidates "$ENV{SUNDIALS_ROOT}")
else()
  set(_ff_candidates ${CMAKE_PREFIX_PATH} /usr/local /usr "${CMAKE_SOURCE_DIR}/.deps/sundials/usr")
endif()

set(_ff_sundials_prefix)
set(_ff_rejected)
foreach(prefix IN LISTS _ff_candidates)
  _ff_probe_sundials("${prefix}")
  if(_ff_problem STREQUAL "")
    set(_ff_sundials_prefix "${prefix}")
    set(_ff_sundials_libs ${_ff_archives})
    break()
  endif()
  string(APPEND _ff_rejected "\n  ${prefix}: ${_ff_problem}")
endforeach()
if(NOT _ff_sundials_prefix)
  message(FATAL_ERROR "FreeFloat: no usable SUNDIALS (static CVODE 6.x, double precision):"
    "${_ff_rejected}\nRun build/setup.sh, or set SUNDIALS_ROOT to such an install.")
endif()

add_library(FreeFloat::cvode INTERFACE IMPORTED GLOBAL)
target_include_directories(FreeFloat::cvode SYSTEM INTERFACE "${_ff_sundials_prefix}/include")
# The archives reference each other; a link group resolves the order.
target_link_libraries(FreeFloat::cvode INTERFACE
  "-Wl,--start-group" ${_ff_sundials_libs} "-Wl,--end-group" m)
message(STATUS "FreeFloat: CVODE from ${_ff_sundials_prefix}")
