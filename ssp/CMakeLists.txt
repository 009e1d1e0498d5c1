# dist/freefloat.ssp: the FMUs of dist/ with the .ssd variants and .ssv sets that the package's
# SSP generator (freefloat/sspgen/writer.py) writes at build time from the FMUs'
# modelDescription.xml and the hand-written table system.toml (DESIGN §1, §7, §8); zipped by
# freefloat/sspgen/package.py (deterministic, atomic). Nothing generated is committed: a port,
# unit or default is written once, in the FMU.
# The FMUs: every one the build makes for dist/ (freefloat_add_fmu records them); the writer
# fails, naming it, when the table uses an FMU that is not among them.
# dist/variants/<Variant>.ssp: one archive per variant, that variant as its SystemStructure.ssd
# with only the FMUs and sets it names (DESIGN §12), for importers that read only that file.
get_property(ssp_fmus GLOBAL PROPERTY FREEFLOAT_FMUS)
list(TRANSFORM ssp_fmus REPLACE "=.*$" "")
set(fmu_files)
set(fmu_targets)
foreach(f IN LISTS ssp_fmus)
  list(APPEND fmu_files "${FREEFLOAT_DIST_DIR}/${f}.fmu")
  list(APPEND fmu_targets fmu_${f}_package)
endforeach()

# The generator reads the table with tomllib (Python 3.11) and needs nothing but the standard
# library: it runs from the source tree (PYTHONPATH) with the system's Python.
find_package(Python3 3.11 COMPONENTS Interpreter REQUIRED)
set(sspgen "${PROJECT_SOURCE_DIR}/freefloat/sspgen")
set(py ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_SOURCE_DIR}" "${Python3_EXECUTABLE}" -m)
set(ssp_table "${CMAKE_CURRENT_SOURCE_DIR}/system.toml")
set(ssp_sources "${CMAKE_CURRENT_BINARY_DIR}/sources")
set(ssp_file "${FREEFLOAT_DIST_DIR}/freefloat.ssp")
add_custom_command(
  OUTPUT "${ssp_file}"
  COMMAND ${py} freefloat.sspgen.writer
          --table "${ssp_table}" --out "${ssp_sources}" ${fmu_files}
  COMMAND ${py} freefloat.sspgen.package
          --output "${ssp_file}" --sources "${ssp_sources}" ${fmu_files}
  COMMAND ${py} freefloat.sspgen.package
          --variants-dir "${FREEFLOAT_DIST_DIR}/variants" --sources "${ssp_sources}"
          ${fmu_files}
  # Target-level dependencies order the FMU packaging first; the files retrigger on change.
  DEPENDS ${fmu_targets} ${fmu_files} "${ssp_table}"
          "${sspgen}/system.py" "${sspgen}/writer.py" "${sspgen}/package.py"
          "${PROJECT_SOURCE_DIR}/freefloat/errors.py"
  COMMENT "Generating the SSP sources, packaging ${ssp_file} and dist/variants" VERBATIM)
add_custom_target(freefloat_ssp ALL DEPENDS "${ssp_file}")


# dist/freefloat-ssp2.ssp: the SSP 2.0 archive of the FMI 3.0 FMUs of dist/fmi3 (DESIGN §19),
# from the same table, written whole by freefloat/sspgen/ssp2.py (arrays connected whole).
get_property(ssp2_fmus GLOBAL PROPERTY FREEFLOAT_FMI3_FMUS)
list(TRANSFORM ssp2_fmus REPLACE "=.*$" "")
set(fmu3_files)
set(fmu3_targets)
foreach(f IN LISTS ssp2_fmus)
  list(APPEND fmu3_files "${FREEFLOAT_DIST_DIR}/fmi3/${f}.fmu")
  list(APPEND fmu3_targets fmu3_${f}_package)
endforeach()
set(ssp2_file "${FREEFLOAT_DIST_DIR}/freefloat-ssp2.ssp")
add_custom_command(
  OUTPUT "${ssp2_file}"
  COMMAND ${py} freefloat.sspgen.ssp2 --table "${ssp_table}" --output "${ssp2_file}"
          ${fmu3_files}
  DEPENDS ${fmu3_targets} ${fmu3_files} "${ssp_table}" "${sspgen}/system.py"
          "${sspgen}/writer.py" "${sspgen}/package.py" "${sspgen}/fmi3.py" "${sspgen}/ssp2.py"
          "${PROJECT_SOURCE_DIR}/freefloat/errors.py"
  COMMENT "Generating and packaging ${ssp2_file}" VERBATIM)
add_custom_target(freefloat_ssp2 ALL DEPENDS "${ssp2_file}")
