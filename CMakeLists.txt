cmake_minimum_required(VERSION 3.25)
project(FreeFloat VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/build/cmake")

# Warnings are errors everywhere (DESIGN §9); FMU code is built with hidden visibility.
add_compile_options(-Wall -Wextra -Wpedantic -Werror)
if(WIN32)
  add_compile_definitions(_USE_MATH_DEFINES)  # M_PI in <cmath> with strict C++17
endif()

set(FREEFLOAT_DIST_DIR "${CMAKE_CURRENT_SOURCE_DIR}/dist" CACHE PATH "Where FMUs and the SSP go")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(FreeFloatSundials)

# The win64 binaries (DESIGN §12): the same project cross-built with MinGW-w64
# (build/cmake/mingw-w64-x86_64.cmake) in <build>/win64, driven from this build (FreeFloatWin64).
# That inner build makes only the FMU binaries and the Wine test harness.
if(CMAKE_CROSSCOMPILING)
  set(FREEFLOAT_BINARIES_ONLY ON)
else()
  set(FREEFLOAT_BINARIES_ONLY OFF)
  enable_testing()
  find_package(GTest REQUIRED)
  include(FreeFloatWin64)
endif()

# Parts, in dependency order. Each folder owns its CMakeLists.txt.
set(_ff_parts fmu/dynamics fmu/common fmu/plant fmu/controller fmu/adaptation fmu/trajectory)
if(FREEFLOAT_BINARIES_ONLY)
  list(APPEND _ff_parts tests/fmu_runner)
else()
  list(APPEND _ff_parts ssp tests/cpp tests/fmu_runner)
endif()
foreach(part IN LISTS _ff_parts)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
