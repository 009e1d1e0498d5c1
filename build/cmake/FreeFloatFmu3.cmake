# The FMI 3.0 co-simulation FMU of every distributed FMU (DESIGN §19), made by
# freefloat_add_fmu(): the same model objects with the fmi3 runtime
# (fmu/common/src/fmi3Functions.cpp), its modelDescription.xml from the same variable table
# (`fmu_<name>_mdgen --fmi3`), packaged as FREEFLOAT_DIST_DIR/fmi3/<name>.fmu with
# binaries/x86_64-linux, binaries/x86_64-windows (the cross build's <build>/win64/binaries/fmi3)
# and sources/ with its buildDescription.xml. Targets: fmu3_<name> (the binary),
# fmu3_<name>_package (part of `all` and of `fmus`).
include_guard(GLOBAL)

set(FREEFLOAT_FMI3_EXPORTS "${CMAKE_CURRENT_LIST_DIR}/fmi3_exports.map" CACHE INTERNAL "")
# <build>/fmus/manifest_fmi3.txt: "<name> fmi3 <path of the .fmu>" per FMI 3.0 FMU, for tests.
set(FREEFLOAT_FMI3_MANIFEST "${PROJECT_BINARY_DIR}/fmus/manifest_fmi3.txt" CACHE INTERNAL "")
file(WRITE "${FREEFLOAT_FMI3_MANIFEST}" "")

# The binary of FMU <name> for FMI 3.0; on Windows (the cross build) into binaries/fmi3/.
function(_ff_fmi3_binary name stage)
  add_library(fmu3_${name} SHARED $<TARGET_OBJECTS:fmu_${name}_model>
                                  $<TARGET_OBJECTS:freefloat_fmi3_runtime>)
  target_link_libraries(fmu3_${name} PRIVATE FreeFloat::fmi ${ARGN})
  if(WIN32)
    set_target_properties(fmu3_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
                          RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/binaries/fmi3")
    target_link_options(fmu3_${name} PRIVATE -s -Wl,--no-undefined -Wl,--exclude-libs,ALL)
    return()
  endif()
  set_target_properties(fmu3_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} SUFFIX ".so"
                        LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/x86_64-linux"
                        LINK_DEPENDS "${FREEFLOAT_FMI3_EXPORTS}")
  target_link_options(fmu3_${name} PRIVATE -static-libstdc++ -static-libgcc
                      -Wl,--no-undefined -Wl,-z,defs -Wl,--exclude-libs,ALL
                      "-Wl,--version-script=${FREEFLOAT_FMI3_EXPORTS}")
endfunction()

# The FMU: description, sources/, the zip. DOCS and JOINTS as freefloat_add_fmu's: for each
# joint count n of a robot model, FREEFLOAT_DIST_DIR/fmi3/descriptions/<name>/<n>/ (the FMI 3.0
# modelDescription.xml and documentation/index.html of an arm of n joints, its arrays of
# dimension n), which `freefloat fmus --fmi 3` puts into the FMU it writes for such a robot.
function(_ff_fmi3_fmu name stage)
  cmake_parse_arguments(PARSE_ARGV 2 F3 "" "" "LIBS;DOCS;JOINTS")
  set(fmu_file "${FREEFLOAT_DIST_DIR}/fmi3/${name}.fmu")
  add_custom_command(
    OUTPUT "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
    COMMAND fmu_${name}_mdgen --fmi3 "${stage}"
    DEPENDS fmu_${name}_mdgen
    COMMENT "Generating the FMI 3.0 modelDescription.xml of ${name}" VERBATIM)
  set(joint_descriptions)
  foreach(n IN LISTS F3_JOINTS)
    set(dir "${FREEFLOAT_DIST_DIR}/fmi3/descriptions/${name}/${n}")
    add_custom_command(
      OUTPUT "${dir}/modelDescription.xml" "${dir}/documentation/index.html"
      COMMAND fmu_${name}_mdgen --fmi3 "${dir}" --joints ${n}
      DEPENDS fmu_${name}_mdgen
      COMMENT "Generating the FMI 3.0 modelDescription.xml of ${name} for ${n} joints" VERBATIM)
    list(APPEND joint_descriptions "${dir}/modelDescription.xml")
  endforeach()
  freefloat_fmu_sources_fmi3(${name} "${stage}" fmu_${name}_model ${F3_LIBS})
  set(entries
    "binaries/x86_64-linux/${name}.so=$<TARGET_FILE:fmu3_${name}>"
    "modelDescription.xml=${stage}/modelDescription.xml"
    "documentation/index.html=${stage}/documentation/index.html"
    "sources/=${stage}/sources")
  set(deps "${stage}/sources.stamp")
  if(TARGET freefloat_win64)
    set(dll "${FREEFLOAT_WIN64_BINARIES}/fmi3/${name}.dll")
    list(APPEND entries "binaries/x86_64-windows/${name}.dll=${dll}")
    list(APPEND deps freefloat_win64 "${dll}")
  endif()
  foreach(doc IN LISTS F3_DOCS)
    get_filename_component(doc_abs "${doc}" ABSOLUTE)
    get_filename_component(doc_name "${doc}" NAME)
    list(APPEND entries "documentation/${doc_name}=${doc_abs}")
    list(APPEND deps "${doc_abs}")
  endforeach()
  add_custom_command(
    OUTPUT "${fmu_file}"
    COMMAND "${FREEFLOAT_PYTHON}" "${FREEFLOAT_PACKAGE_FMU}" --output "${fmu_file}"
            --model-identifier ${name} ${entries}
    DEPENDS fmu3_${name} "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
            "${FREEFLOAT_PACKAGE_FMU}" ${deps}
    COMMENT "Packaging ${fmu_file}" VERBATIM)
  add_custom_target(fmu3_${name}_package ALL DEPENDS "${fmu_file}" ${joint_descriptions})
  add_dependencies(fmus fmu3_${name}_package)
  # Every FMI 3.0 FMU of the build with the folder of its unzipped layout (tests/fuzz).
  set_property(GLOBAL APPEND PROPERTY FREEFLOAT_FMI3_FMUS "${name}=${stage}")
  file(APPEND "${FREEFLOAT_FMI3_MANIFEST}" "${name} fmi3 ${fmu_file}\n")
endfunction()
