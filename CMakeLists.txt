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

# FREEFLOAT_SANITIZE: every FMU, test and tool with AddressSanitizer (LeakSanitizer included)
# and UndefinedBehaviorSanitizer, aborting at the first report. Its FMUs need the sanitizer
# runtime in the process that loads them (tests/fuzz/fmi_fuzz is built with it too), so they
# go to <build>/dist, never to the dist/ that users load.
option(FREEFLOAT_SANITIZE "Build with ASan + UBSan, no recovery (into <build>/dist)" OFF)
if(FREEFLOAT_SANITIZE)
  # -O1: what the sanitizers' documentation advises (usable stacks, tolerable speed); with a
  # Debug build type, Eigen's and the standard library's assertions are on as well.
  # GCC's -Wmaybe-uninitialized gives false positives under the sanitizers' instrumentation
  # (GCC manual, -fsanitize=address; seen in std::regex of libstdc++ 12): off there only.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -O1 -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
  set(default_dist "${PROJECT_BINARY_DIR}/dist")
else()
  set(default_dist "${CMAKE_CURRENT_SOURCE_DIR}/dist")
endif()
set(FREEFLOAT_DIST_DIR "${default_dist}" CACHE PATH "Where FMUs and the SSP go")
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
set(_ff_parts fmu/dynamics fmu/common fmu/robot_fmi fmu/plant fmu/controller fmu/adaptation
    fmu/trajectory fmu/sensor fmu/target)
if(FREEFLOAT_BINARIES_ONLY)
  list(APPEND _ff_parts tests/fmu_runner)
else()
  list(APPEND _ff_parts ssp bench tests/cpp tests/fuzz tests/fmu_runner tests/c_fmus
       examples/controller_c)
endif()
foreach(part IN LISTS _ff_parts)
  if(FREEFLOAT_SANITIZE AND part MATCHES "^(bench|tests/c_fmus|examples/)")
    # benchmarks measure the normal build; the plain C FMUs load into processes without the
    # sanitizer runtime
    continue()
  endif()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
# `make dist` (and `make table4`): what users load, nothing else: every FMU of dist/ and the
# SSP archives (ssp/CMakeLists.txt's freefloat_ssp depends on every FMU's packaging).
if(NOT FREEFLOAT_BINARIES_ONLY)
  add_custom_target(freefloat_dist DEPENDS freefloat_ssp freefloat_ssp2)
endif()
