# The example controller FMU of the README ("Your own FMU"): joint_pd.fmu from joint_pd.c.
# Part of `make build` (into <build>/examples/joint_pd.fmu); also builds on its own:
#   cmake -S examples/controller_c -B /tmp/joint_pd && cmake --build /tmp/joint_pd
# (then /tmp/joint_pd/joint_pd.fmu).
cmake_minimum_required(VERSION 3.20)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(joint_pd LANGUAGES C)
  add_compile_options(-Wall -Wextra -Wpedantic -Werror)
  set(out "${CMAKE_CURRENT_BINARY_DIR}")
else()
  set(out "${PROJECT_BINARY_DIR}/examples")
endif()
include("${CMAKE_CURRENT_LIST_DIR}/../../build/cmake/FreeFloatCFmu.cmake")
freefloat_add_c_fmu(NAME joint_pd SOURCE joint_pd.c OUTPUT_DIR "${out}")
