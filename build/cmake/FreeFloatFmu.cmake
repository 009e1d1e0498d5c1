# freefloat_add_fmu(NAME <modelIdentifier> SOURCES <src...> [LIBS <lib...>] [DOCS <file...>]
#                   [DIST ON|OFF] [JOINTS <n...>])
#
# Builds one FMI 2.0 co-simulation FMU from model sources that define FF_FMI_REGISTER_MODEL
# (and, with DIST ON, its FMI 3.0 form dist/fmi3/<NAME>.fmu, FreeFloatFmu3.cmake):
#   - <NAME>.so (no lib prefix): model objects + the layer's runtime, hidden visibility, only
#     fmi2* exported (version script), libstdc++/libgcc linked statically, no undefined symbols;
#   - fmu_<NAME>_mdgen: the same model objects + the generator, run at build time to write
#     modelDescription.xml and documentation/index.html (one table, one GUID function);
#   - the zip <NAME>.fmu in FREEFLOAT_DIST_DIR (DIST ON, the default) or in
#     <build>/fmus (DIST OFF, for test FMUs), written atomically by build/package_fmu.py.
#     DOCS files go to documentation/ inside the FMU.
#   - JOINTS (a robot model, FF_FMI_REGISTER_ROBOT_MODEL): FREEFLOAT_DIST_DIR/descriptions/
#     <NAME>/<n>/modelDescription.xml and documentation/index.html for an arm of each count n,
#     which `freefloat fmus` puts into the FMU it writes for a robot of n joints (the binary is
#     the same; its resources/parameters.txt says n); their FMI 3.0 forms in
#     FREEFLOAT_DIST_DIR/fmi3/descriptions/<NAME>/<n>/ (`freefloat fmus --fmi 3`).
# Targets: fmu_<NAME>_model (OBJECT), fmu_<NAME> (the .so), fmu_<NAME>_mdgen, fmu_<NAME>_package
# (part of `all`), and `fmus`, which depends on every FMU. <build>/fmus/manifest.txt lists them.
include_guard(GLOBAL)
include(FreeFloatFmuSources)
include(FreeFloatFmu3)
include(FreeFloatFmuMe)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
# Cached: find_package results are directory-scoped, and the FMU folders are siblings.
set(FREEFLOAT_PYTHON "${Python3_EXECUTABLE}" CACHE INTERNAL "")
set(FREEFLOAT_PACKAGE_FMU "${CMAKE_CURRENT_LIST_DIR}/../package_fmu.py" CACHE INTERNAL "")
set(FREEFLOAT_FMI_EXPORTS "${CMAKE_CURRENT_LIST_DIR}/fmi2_exports.map" CACHE INTERNAL "")
if(NOT TARGET fmus)
  add_custom_target(fmus)
endif()
# <build>/fmus/manifest.txt: one line "<name> <dist|test> <path of the .fmu>" per FMU of this
# configuration, so that tests know which FMUs the build must have made.
set(FREEFLOAT_FMU_MANIFEST "${PROJECT_BINARY_DIR}/fmus/manifest.txt" CACHE INTERNAL "")
file(WRITE "${FREEFLOAT_FMU_MANIFEST}" "")

function(freefloat_add_fmu)
  cmake_parse_arguments(PARSE_ARGV 0 FMU "" "NAME;DIST" "SOURCES;LIBS;DOCS;JOINTS")
  if(NOT FMU_NAME OR NOT FMU_SOURCES)
    message(FATAL_ERROR "freefloat_add_fmu: NAME and SOURCES are required")
  endif()
  if(FMU_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "freefloat_add_fmu(${FMU_NAME}): unknown arguments ${FMU_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT DEFINED FMU_DIST)
    set(FMU_DIST ON)
  endif()
  set(name ${FMU_NAME})
  if(FMU_DIST)
    set(out_dir "${FREEFLOAT_DIST_DIR}")
  else()
    set(out_dir "${PROJECT_BINARY_DIR}/fmus")
  endif()
  set(stage "${CMAKE_CURRENT_BINARY_DIR}/${name}.fmu.d")
  set(fmu_file "${out_dir}/${name}.fmu")
  if(FREEFLOAT_BINARIES_ONLY AND NOT FMU_DIST)
    return()  # the cross build makes the binaries of the distributed FMUs only
  endif()

  # Model objects, compiled once for both the binary and the generator.
  add_library(fmu_${name}_model OBJECT ${FMU_SOURCES})
  # What freefloat_hosted_model() needs to build the same model without the FMI layer.
  list(TRANSFORM FMU_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/" REGEX "^[^/]")
  set_property(GLOBAL PROPERTY FREEFLOAT_FMU_${name}_SOURCES ${FMU_SOURCES})
  set_property(GLOBAL PROPERTY FREEFLOAT_FMU_${name}_LIBS ${FMU_LIBS})
  target_link_libraries(fmu_${name}_model PUBLIC FreeFloat::fmi ${FMU_LIBS})
  set_target_properties(fmu_${name}_model PROPERTIES CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

  add_library(fmu_${name} SHARED $<TARGET_OBJECTS:fmu_${name}_model>
                                  $<TARGET_OBJECTS:freefloat_fmi_runtime>)
  target_link_libraries(fmu_${name} PRIVATE FreeFloat::fmi ${FMU_LIBS})
  if(WIN32)
    # <build>/binaries/<id>.dll: exports are the FMI header's __declspec(dllexport) functions
    # only; the runtime of the compiler is linked in (see the toolchain file), no lib prefix,
    # no import library.
    set_target_properties(fmu_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
                          RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/binaries")
    target_link_options(fmu_${name} PRIVATE -s -Wl,--no-undefined -Wl,--exclude-libs,ALL)
    if(FMU_DIST)
      _ff_fmi3_binary(${name} "" ${FMU_LIBS})
    endif()
    return()
  endif()
  set_target_properties(fmu_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name} SUFFIX ".so"
                        LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/linux64"
                        LINK_DEPENDS "${FREEFLOAT_FMI_EXPORTS}")
  target_link_options(fmu_${name} PRIVATE -static-libstdc++ -static-libgcc
                      -Wl,--no-undefined -Wl,-z,defs -Wl,--exclude-libs,ALL
                      "-Wl,--version-script=${FREEFLOAT_FMI_EXPORTS}")

  add_executable(fmu_${name}_mdgen $<TARGET_OBJECTS:fmu_${name}_model>
                                   "${FREEFLOAT_GENERATOR_MAIN}")
  target_link_libraries(fmu_${name}_mdgen PRIVATE freefloat_fmi_generator FreeFloat::fmi
                        ${FMU_LIBS})

  # FMUs for dist/ carry sources/ (FreeFloatFmuSources.cmake), listed in <SourceFiles>.
  set(source_list)
  set(source_entries)
  if(FMU_DIST)
    freefloat_fmu_sources(${name} "${stage}" fmu_${name}_model ${FMU_LIBS})
    set(source_list "${stage}/source_files.txt")
    set(source_entries "sources/=${stage}/sources")
  endif()
  add_custom_command(
    OUTPUT "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
    COMMAND fmu_${name}_mdgen "${stage}" ${source_list}
    DEPENDS fmu_${name}_mdgen ${source_list}
    COMMENT "Generating modelDescription.xml of ${name}" VERBATIM)
  set(joint_descriptions)
  foreach(n IN LISTS FMU_JOINTS)
    set(dir "${FREEFLOAT_DIST_DIR}/descriptions/${name}/${n}")
    add_custom_command(
      OUTPUT "${dir}/modelDescription.xml" "${dir}/documentation/index.html"
      COMMAND fmu_${name}_mdgen "${dir}" ${source_list} --joints ${n}
      DEPENDS fmu_${name}_mdgen ${source_list}
      COMMENT "Generating modelDescription.xml of ${name} for ${n} joints" VERBATIM)
    list(APPEND joint_descriptions "${dir}/modelDescription.xml")
  endforeach()

  set(entries
    "binaries/linux64/${name}.so=$<TARGET_FILE:fmu_${name}>"
    "modelDescription.xml=${stage}/modelDescription.xml"
    "documentation/index.html=${stage}/documentation/index.html" ${source_entries})
  set(doc_deps)
  if(FMU_DIST)
    list(APPEND doc_deps "${stage}/sources.stamp")
  endif()
  if(FMU_DIST AND TARGET freefloat_win64)
    # Built by the cross build (FreeFloatWin64.cmake), which runs before the packaging.
    set(dll "${FREEFLOAT_WIN64_BINARIES}/${name}.dll")
    list(APPEND entries "binaries/win64/${name}.dll=${dll}")
    list(APPEND doc_deps freefloat_win64 "${dll}")
  endif()
  foreach(doc IN LISTS FMU_DOCS)
    get_filename_component(doc_abs "${doc}" ABSOLUTE)
    get_filename_component(doc_name "${doc}" NAME)
    list(APPEND entries "documentation/${doc_name}=${doc_abs}")
    list(APPEND doc_deps "${doc_abs}")
  endforeach()
  add_custom_command(
    OUTPUT "${fmu_file}"
    COMMAND "${FREEFLOAT_PYTHON}" "${FREEFLOAT_PACKAGE_FMU}" --output "${fmu_file}"
            --model-identifier ${name} ${entries}
    DEPENDS fmu_${name} "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
            "${FREEFLOAT_PACKAGE_FMU}" ${doc_deps}
    COMMENT "Packaging ${fmu_file}" VERBATIM)
  add_custom_target(fmu_${name}_package ALL DEPENDS "${fmu_file}" ${joint_descriptions})
  add_dependencies(fmus fmu_${name}_package)
  if(FMU_DIST)
    # Every shipped FMU of the build, with the folder of its unzipped layout (tests/fuzz).
    # Test FMUs (DIST OFF) are left out: the probe returns fmi2Fatal on request.
    set_property(GLOBAL APPEND PROPERTY FREEFLOAT_FMUS "${name}=${stage}")
    file(APPEND "${FREEFLOAT_FMU_MANIFEST}" "${name} dist ${fmu_file}\n")
    # The FMI 3.0 form of the same FMU (DESIGN §19, FreeFloatFmu3.cmake).
    set(stage3 "${CMAKE_CURRENT_BINARY_DIR}/${name}.fmi3.d")
    _ff_fmi3_binary(${name} "${stage3}" ${FMU_LIBS})
    _ff_fmi3_fmu(${name} "${stage3}" LIBS ${FMU_LIBS} DOCS ${FMU_DOCS} JOINTS ${FMU_JOINTS})
  else()
    file(APPEND "${FREEFLOAT_FMU_MANIFEST}" "${name} test ${fmu_file}\n")
  endif()
endfunction()

# fmu_<name>_hosted: the model objects of FMU <name> compiled with FF_FMI_REGISTER_AS=<name>,
# so that one program can link the models of several FMUs and call them directly, without the
# fmi2* layer (bench/monolithic.cpp, the controller and adaptation allocation test). Made on
# first use, after the FMU's freefloat_add_fmu().
function(freefloat_hosted_model name)
  if(TARGET fmu_${name}_hosted)
    return()
  endif()
  get_property(sources GLOBAL PROPERTY FREEFLOAT_FMU_${name}_SOURCES)
  get_property(libs GLOBAL PROPERTY FREEFLOAT_FMU_${name}_LIBS)
  if(NOT sources)
    message(FATAL_ERROR "freefloat_hosted_model(${name}): no FMU ${name} declared before")
  endif()
  add_library(fmu_${name}_hosted STATIC ${sources})
  target_compile_definitions(fmu_${name}_hosted PRIVATE FF_FMI_REGISTER_AS=${name})
  target_link_libraries(fmu_${name}_hosted PUBLIC FreeFloat::fmi ${libs})
endfunction()
