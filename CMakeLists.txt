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

set(FREEFLOAT_DIST_DIR "${CMAKE_CURRENT_SOURCE_DIR}/dist" CACHE PATH "Where FMUs and the SSP go")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(FreeFloatSundials)

enable_testing()
find_package(GTest REQUIRED)

# Parts, in dependency order. Each folder owns its CMakeLists.txt.
foreach(part fmu/dynamics fmu/common fmu/robot_fmi fmu/plant fmu/controller fmu/adaptation fmu/trajectory ssp tests/cpp)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
