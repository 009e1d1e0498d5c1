# freefloat_add_me_fmu(NAME <modelIdentifier> [LIBS <lib...>] [DOCS <file...>])
#
# The FMI 2.0 Model Exchange form of an FMU already declared with freefloat_add_fmu() whose
# table has continuous states (the plant, DESIGN §19): its model objects with the layer's
# Model Exchange runtime (freefloat_fmi_me_runtime), modelDescription.xml from
# `fmu_<NAME>_mdgen --me`, packaged as FREEFLOAT_DIST_DIR/me/<NAME>.fmu with binaries/linux64
# and binaries/win64 (the cross build's <build>/win64/binaries/me). No sources/: that folder's
# CMakeLists.txt builds the co-simulation runtime. Targets: fmume_<NAME>, fmume_<NAME>_package.
include_guard(GLOBAL)
include(FreeFloatFmuBinary)
include(FreeFloatFmuPackage)

set(FREEFLOAT_ME_MANIFEST "${PROJECT_BINARY_DIR}/fmus/manifest_me.txt" CACHE INTERNAL "")
file(WRITE "${FREEFLOAT_ME_MANIFEST}" "")

function(freefloat_add_me_fmu)
  cmake_parse_arguments(PARSE_ARGV 0 ME "" "NAME" "LIBS;DOCS")
  set(name ${ME_NAME})
  if(NOT TARGET fmu_${name}_model)
    message(FATAL_ERROR "freefloat_add_me_fmu(${name}): declare it with freefloat_add_fmu first")
  endif()
  set(stage "${CMAKE_CURRENT_BINARY_DIR}/${name}.me.d")
  freefloat_fmu_binary(fmume_${name} ${name} freefloat_fmi_me_runtime "${stage}/binaries/linux64"
                       "${PROJECT_BINARY_DIR}/binaries/me" "${FREEFLOAT_FMI_EXPORTS}" ${ME_LIBS})
  if(WIN32)
    return()
  endif()
  add_custom_command(
    OUTPUT "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
    COMMAND fmu_${name}_mdgen --me "${stage}"
    DEPENDS fmu_${name}_mdgen
    COMMENT "Generating the Model Exchange modelDescription.xml of ${name}" VERBATIM)
  set(fmu_file "${FREEFLOAT_DIST_DIR}/me/${name}.fmu")
  set(entries
    "binaries/linux64/${name}.so=$<TARGET_FILE:fmume_${name}>"
    "modelDescription.xml=${stage}/modelDescription.xml"
    "documentation/index.html=${stage}/documentation/index.html")
  set(deps)
  if(TARGET freefloat_win64)
    set(dll "${FREEFLOAT_WIN64_BINARIES}/me/${name}.dll")
    list(APPEND entries "binaries/win64/${name}.dll=${dll}")
    list(APPEND deps freefloat_win64 "${dll}")
  endif()
  freefloat_package_fmu(${name} fmume_${name} "${stage}" "${fmu_file}"
                        ENTRIES ${entries} DEPENDS ${deps} DOCS ${ME_DOCS})
  add_custom_target(fmume_${name}_package ALL DEPENDS "${fmu_file}")
  add_dependencies(fmus fmume_${name}_package)
  set_property(GLOBAL APPEND PROPERTY FREEFLOAT_ME_FMUS "${name}=${stage}")
  file(APPEND "${FREEFLOAT_ME_MANIFEST}" "${name} me ${fmu_file}\n")
endfunction()
