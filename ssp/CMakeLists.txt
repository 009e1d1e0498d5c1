# dist/freefloat.ssp: the .ssd variants and .ssv sets of this folder with the six FMUs of
# dist/ (DESIGN §1, §7, §8), zipped by package_ssp.py (deterministic, atomic). The sources are
# written by generate.py and committed; a pytest checks that they are current.
set(ssp_fmus plant controller controller_gj adaptation trajectory sensor)
set(fmu_files)
set(fmu_targets)
foreach(f IN LISTS ssp_fmus)
  if(NOT TARGET fmu_${f}_package)
    message(STATUS "ssp: no FMU '${f}' in this build, dist/freefloat.ssp is not built")
    return()
  endif()
  list(APPEND fmu_files "${FREEFLOAT_DIST_DIR}/${f}.fmu")
  list(APPEND fmu_targets fmu_${f}_package)
endforeach()

find_package(Python3 COMPONENTS Interpreter REQUIRED)
file(GLOB ssp_sources CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/*.ssd" "${CMAKE_CURRENT_SOURCE_DIR}/resources/*.ssv")
set(ssp_file "${FREEFLOAT_DIST_DIR}/freefloat.ssp")
add_custom_command(
  OUTPUT "${ssp_file}"
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
          --output "${ssp_file}" --sources "${CMAKE_CURRENT_SOURCE_DIR}" ${fmu_files}
  # Target-level dependencies order the FMU packaging first; the files retrigger on change.
  DEPENDS ${fmu_targets} ${fmu_files} ${ssp_sources}
          "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
  COMMENT "Packaging ${ssp_file}" VERBATIM)
add_custom_target(freefloat_ssp ALL DEPENDS "${ssp_file}")
