# dist/freefloat.ssp: the .ssd variants and .ssv sets of this folder with the FMUs of
# dist/ (DESIGN §1, §7, §8), zipped by package_ssp.py (deterministic, atomic). The sources are
# written by generate.py and committed; a pytest checks that they are current.
# Every FMU the build makes for dist/ (freefloat_add_fmu records them), whatever the SSDs use;
# package_ssp.py checks that each FMU an SSD names is among them.
get_property(ssp_fmus GLOBAL PROPERTY FREEFLOAT_FMUS)
list(TRANSFORM ssp_fmus REPLACE "=.*$" "")
set(fmu_files)
set(fmu_targets)
foreach(f IN LISTS ssp_fmus)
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

# dist/variants/<Variant>.ssp: one archive per .ssd, that variant as its SystemStructure.ssd
# (DESIGN §12), for importers that read only that file.
file(GLOB ssp_variants CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.ssd")
set(variant_files)
foreach(ssd IN LISTS ssp_variants)
  get_filename_component(variant "${ssd}" NAME_WE)
  set(out "${FREEFLOAT_DIST_DIR}/variants/${variant}.ssp")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
            --output "${out}" --variant ${variant} --sources "${CMAKE_CURRENT_SOURCE_DIR}"
            ${fmu_files}
    DEPENDS ${fmu_targets} ${fmu_files} ${ssp_sources}
            "${CMAKE_CURRENT_SOURCE_DIR}/package_ssp.py"
    COMMENT "Packaging ${out}" VERBATIM)
  list(APPEND variant_files "${out}")
endforeach()
add_custom_target(freefloat_ssp_variants ALL DEPENDS ${variant_files})
