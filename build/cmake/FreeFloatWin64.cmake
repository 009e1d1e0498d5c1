# The win64 FMU binaries (DESIGN §12): this project configured a second time, in
# <build>/win64, with the MinGW-w64 toolchain file and the CVODE that build/setup.sh built for
# that target (.deps/sundials-win64). It runs as part of every build (BUILD_ALWAYS: its own
# make decides what is out of date) and leaves <build>/win64/binaries/<id>.dll, which
# freefloat_add_fmu packs as binaries/win64/<id>.dll, and the Wine test harness
# <build>/win64/tests/fmu_runner/fmu_runner.exe (and fmu_runner3.exe, for FMI 3.0).
#   FREEFLOAT_WIN64=OFF builds linux64 FMUs only (say so to package without win64 binaries).
include_guard(GLOBAL)
include(ExternalProject)

option(FREEFLOAT_WIN64 "Cross-build binaries/win64 into every FMU (MinGW-w64)" ON)
set(FREEFLOAT_WIN64_BUILD "${PROJECT_BINARY_DIR}/win64" CACHE INTERNAL "")
set(FREEFLOAT_WIN64_BINARIES "${FREEFLOAT_WIN64_BUILD}/binaries" CACHE INTERNAL "")
if(NOT FREEFLOAT_WIN64)
  message(STATUS "FreeFloat: FREEFLOAT_WIN64=OFF, the FMUs carry binaries/linux64 only")
  return()
endif()

set(_ff_toolchain "${CMAKE_CURRENT_LIST_DIR}/mingw-w64-x86_64.cmake")
find_program(_ff_mingw_cxx x86_64-w64-mingw32-g++-win32)
if(NOT _ff_mingw_cxx)
  message(FATAL_ERROR "FreeFloat: no x86_64-w64-mingw32-g++-win32 for the win64 binaries: run "
    "build/setup.sh (g++-mingw-w64-x86-64-win32), or configure with -DFREEFLOAT_WIN64=OFF")
endif()
set(_ff_win64_sundials "${PROJECT_SOURCE_DIR}/.deps/sundials-win64")
if(DEFINED FREEFLOAT_WIN64_SUNDIALS_ROOT)
  set(_ff_win64_sundials "${FREEFLOAT_WIN64_SUNDIALS_ROOT}")
endif()

ExternalProject_Add(freefloat_win64
  SOURCE_DIR "${PROJECT_SOURCE_DIR}"
  BINARY_DIR "${FREEFLOAT_WIN64_BUILD}"
  CMAKE_ARGS "-DCMAKE_TOOLCHAIN_FILE=${_ff_toolchain}" "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
             "-DSUNDIALS_ROOT=${_ff_win64_sundials}"
             "-DEigen3_DIR=${Eigen3_DIR}"
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  USES_TERMINAL_BUILD OFF)
# The Wine test harness of the cross build is a test target: `make build` (ALL) builds it after
# the binaries, the dist/ target that `make table4` builds does not (the cross build's own ALL
# leaves it out, tests/fmu_runner/CMakeLists.txt).
add_custom_target(freefloat_win64_runner ALL
  COMMAND ${CMAKE_COMMAND} --build "${FREEFLOAT_WIN64_BUILD}" --target fmu_runner fmu_runner3
  COMMENT "Building the win64 test harness (tests/fmu_runner) for the Wine tests" VERBATIM)
add_dependencies(freefloat_win64_runner freefloat_win64)
