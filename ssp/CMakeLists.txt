# dist/freefloat.ssp: the six FMUs of dist/ with the .ssd variants and .ssv sets that
# generate.py writes at build time from the FMUs' modelDescription.xml and the hand-written
# table system.toml (DESIGN §1, §7, §8); zipped by package_ssp.py (deterministic, atomic).
# Nothing generated is committed: a port, unit or default is written once, in the FMU.
# generate.py fails, naming it, when the table uses an FMU that is not in this list.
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

# generate.py reads the table with tomllib (Python 3.11).
find_package(Python3 3.11 COMPONENTS Interpreter REQUIRED)
set(ssp_table "${CMAKE_CURRENT_SOURCE_DIR}/system.toml")
set(ssp_sources "${CMAKE_CURRENT_BINARY_DIR}/sources")
set(ssp_file "${FREEFLOAT_DIST_DIR}/freefloat.ssp")
add_custom_command(
  OUTPUT "${ssp_file}"
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/generate.py"
          --table "${ssp_table}" --out "${ssp_sources}" ${fmu_files}
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
          --output "${ssp_file}" --sources "${ssp_sources}" ${fmu_files}
  # Target-level dependencies order the FMU packaging first; the files retrigger on change.
  DEPENDS ${fmu_targets} ${fmu_files} "${ssp_table}"
          "${CMAKE_CURRENT_SOURCE_DIR}/generate.py" "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
  COMMENT "Generating the SSP sources and packaging ${ssp_file}" VERBATIM)
add_custom_target(freefloat_ssp ALL DEPENDS "${ssp_file}")
