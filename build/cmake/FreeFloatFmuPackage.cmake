# freefloat_package_fmu(<name> <binary> <stage> <fmu_file> [ENTRIES <entry...>]
#                       [DEPENDS <dep...>] [DOCS <file...>])
#
# The zip <fmu_file> of FMU <name>, one for each of its forms (FreeFloatFmu.cmake,
# FreeFloatFmu3.cmake, FreeFloatFmuMe.cmake), written atomically by build/package_fmu.py:
# ENTRIES ("<path in the FMU>=<file or folder>"), then each of DOCS as documentation/<its name>.
# Made again when the binary target <binary>, <stage>/modelDescription.xml,
# <stage>/documentation/index.html, the packaging script, DEPENDS or a DOCS file changes.
include_guard(GLOBAL)

function(freefloat_package_fmu name binary stage fmu_file)
  cmake_parse_arguments(PARSE_ARGV 4 PKG "" "" "ENTRIES;DEPENDS;DOCS")
  set(entries ${PKG_ENTRIES})
  set(deps ${PKG_DEPENDS})
  foreach(doc IN LISTS PKG_DOCS)
    get_filename_component(doc_abs "${doc}" ABSOLUTE)
    get_filename_component(doc_name "${doc}" NAME)
    list(APPEND entries "documentation/${doc_name}=${doc_abs}")
    list(APPEND deps "${doc_abs}")
  endforeach()
  add_custom_command(
    OUTPUT "${fmu_file}"
    COMMAND "${FREEFLOAT_PYTHON}" "${FREEFLOAT_PACKAGE_FMU}" --output "${fmu_file}"
            --model-identifier ${name} ${entries}
    DEPENDS ${binary} "${stage}/modelDescription.xml" "${stage}/documentation/index.html"
            "${FREEFLOAT_PACKAGE_FMU}" ${deps}
    COMMENT "Packaging ${fmu_file}" VERBATIM)
endfunction()
