# The example controller FMU (docs/own-fmu.md): joint_pd.fmu from joint_pd.c and the FMI
# 2.0 headers in third_party/fmi2/ (the standard's own files, as fmi-standard.org ships them).
# Nothing outside this folder is needed: copy it anywhere and
#   cmake -S controller_c -B build && cmake --build build      (then build/joint_pd.fmu)
# Part of FreeFloat's `make build` too (into <build>/examples/joint_pd.fmu).
cmake_minimum_required(VERSION 3.20)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(joint_pd LANGUAGES C)
  add_compile_options(-Wall -Wextra -Wpedantic -Werror)
  set(out "${CMAKE_CURRENT_BINARY_DIR}")
else()
  set(out "${PROJECT_BINARY_DIR}/examples")
endif()

set(FMI2_INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi2" CACHE PATH
    "The FMI 2.0 headers (fmi2Functions.h)")
find_path(FMI2_HEADERS fmi2Functions.h PATHS "${FMI2_INCLUDE_DIR}" NO_DEFAULT_PATH REQUIRED)

# The FMU's platform folder (FMI 2.0 §2.3): linux64, darwin64 or win64 on 64-bit machines.
if(WIN32)
  set(platform win64)
elseif(APPLE)
  set(platform darwin64)
else()
  set(platform linux64)
endif()

# joint_pd: the FMU's shared library; joint_pd_md: the same file as a program that writes the
# modelDescription.xml (-DFMU_WRITE_MODEL_DESCRIPTION), run at build time.
set(stage "${CMAKE_CURRENT_BINARY_DIR}/joint_pd.fmu.d")
add_library(joint_pd SHARED joint_pd.c)
add_executable(joint_pd_md joint_pd.c)
foreach(t joint_pd joint_pd_md)
  target_include_directories(${t} SYSTEM PRIVATE "${FMI2_HEADERS}")
  target_compile_definitions(${t} PRIVATE FMU_MODEL_IDENTIFIER=joint_pd)
endforeach()
target_compile_definitions(joint_pd_md PRIVATE FMU_WRITE_MODEL_DESCRIPTION)
set_target_properties(joint_pd PROPERTIES PREFIX "" OUTPUT_NAME joint_pd
                      C_VISIBILITY_PRESET default
                      LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/${platform}"
                      RUNTIME_OUTPUT_DIRECTORY "${stage}/binaries/${platform}")
if(NOT APPLE AND NOT WIN32)
  target_link_options(joint_pd PRIVATE -Wl,--no-undefined)
endif()
add_custom_command(
  OUTPUT "${stage}/modelDescription.xml"
  COMMAND joint_pd_md "${stage}/modelDescription.xml"
  DEPENDS joint_pd_md
  COMMENT "Generating modelDescription.xml of joint_pd" VERBATIM)
add_custom_command(
  OUTPUT "${out}/joint_pd.fmu"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${out}"
  COMMAND "${CMAKE_COMMAND}" -E tar cf "${out}/joint_pd.fmu" --format=zip modelDescription.xml
          "binaries/${platform}/$<TARGET_FILE_NAME:joint_pd>"
  WORKING_DIRECTORY "${stage}"
  DEPENDS joint_pd "${stage}/modelDescription.xml"
  COMMENT "Packaging ${out}/joint_pd.fmu" VERBATIM)
add_custom_target(joint_pd_fmu ALL DEPENDS "${out}/joint_pd.fmu")
