# freefloat_add_c_fmu(NAME <modelIdentifier> SOURCE <file.c> OUTPUT_DIR <dir>
#                     [DEFINITIONS <def...>])
#
# An FMI 2.0 co-simulation FMU from one C file that also writes its own modelDescription.xml
# when compiled as a program with -DFMU_WRITE_MODEL_DESCRIPTION (examples/controller_c,
# tests/c_fmus): <NAME>.so, the program <NAME>_md run at build time, and the zip
# <OUTPUT_DIR>/<NAME>.fmu with modelDescription.xml and binaries/linux64/<NAME>.so. No
# dependency beyond the FMI 2.0 headers (FMI2_INCLUDE_DIR, default the copy in fmu/common), so
# a user's FMU built this way is what any exporter of C code makes.
include_guard(GLOBAL)
set(FMI2_INCLUDE_DIR "${CMAKE_CURRENT_LIST_DIR}/../../fmu/common/third_party/fmi2"
    CACHE PATH "The FMI 2.0 headers (fmi2Functions.h)")

function(freefloat_add_c_fmu)
  cmake_parse_arguments(PARSE_ARGV 0 F "" "NAME;SOURCE;OUTPUT_DIR" "DEFINITIONS")
  if(NOT F_NAME OR NOT F_SOURCE OR NOT F_OUTPUT_DIR)
    message(FATAL_ERROR "freefloat_add_c_fmu: NAME, SOURCE and OUTPUT_DIR are required")
  endif()
  set(stage "${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}.fmu.d")
  set(fmu "${F_OUTPUT_DIR}/${F_NAME}.fmu")
  add_library(${F_NAME} SHARED "${F_SOURCE}")
  add_executable(${F_NAME}_md "${F_SOURCE}")
  foreach(t ${F_NAME} ${F_NAME}_md)
    target_include_directories(${t} SYSTEM PRIVATE "${FMI2_INCLUDE_DIR}")
    target_compile_definitions(${t} PRIVATE FMU_MODEL_IDENTIFIER=${F_NAME} ${F_DEFINITIONS})
  endforeach()
  target_compile_definitions(${F_NAME}_md PRIVATE FMU_WRITE_MODEL_DESCRIPTION)
  set_target_properties(${F_NAME} PROPERTIES PREFIX "" OUTPUT_NAME ${F_NAME} SUFFIX ".so"
                        C_VISIBILITY_PRESET default
                        LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/linux64")
  target_link_options(${F_NAME} PRIVATE -Wl,--no-undefined)
  add_custom_command(
    OUTPUT "${stage}/modelDescription.xml"
    COMMAND ${F_NAME}_md "${stage}/modelDescription.xml"
    DEPENDS ${F_NAME}_md
    COMMENT "Generating modelDescription.xml of ${F_NAME}" VERBATIM)
  add_custom_command(
    OUTPUT "${fmu}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${F_OUTPUT_DIR}"
    COMMAND "${CMAKE_COMMAND}" -E tar cf "${fmu}" --format=zip modelDescription.xml
            "binaries/linux64/${F_NAME}.so"
    WORKING_DIRECTORY "${stage}"
    DEPENDS ${F_NAME} "${stage}/modelDescription.xml"
    COMMENT "Packaging ${fmu}" VERBATIM)
  add_custom_target(${F_NAME}_fmu ALL DEPENDS "${fmu}")
endfunction()
