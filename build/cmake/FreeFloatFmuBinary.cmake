# freefloat_fmu_binary(<target> <name> <runtime> <linux_dir> <windows_dir> <exports> [<lib...>])
#
# The shared library <target> of FMU <name>, one for each of its forms (FMI 2.0 co-simulation,
# FreeFloatFmu.cmake; FMI 3.0, FreeFloatFmu3.cmake; FMI 2.0 Model Exchange, FreeFloatFmuMe.cmake):
# the model objects fmu_<name>_model with those of the OBJECT library <runtime>, linked with
# FreeFloat::fmi and the libs, named <name> without a lib prefix and with no undefined symbols.
#   - Windows (the cross build): <windows_dir>/<name>.dll, exports the FMI header's
#     __declspec(dllexport) functions only, the compiler's runtime linked in (the toolchain
#     file), stripped, no import library;
#   - otherwise: <linux_dir>/<name>.so, only the symbols of the version script <exports>
#     exported, libstdc++ and libgcc linked statically.
include_guard(GLOBAL)

function(freefloat_fmu_binary target name runtime linux_dir windows_dir exports)
  add_library(${target} SHARED $<TARGET_OBJECTS:fmu_${name}_model>
                               $<TARGET_OBJECTS:${runtime}>)
  target_link_libraries(${target} PRIVATE FreeFloat::fmi ${ARGN})
  if(WIN32)
    set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
                          RUNTIME_OUTPUT_DIRECTORY "${windows_dir}")
    target_link_options(${target} PRIVATE -s -Wl,--no-undefined -Wl,--exclude-libs,ALL)
    return()
  endif()
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name} SUFFIX ".so"
                        LIBRARY_OUTPUT_DIRECTORY "${linux_dir}" LINK_DEPENDS "${exports}")
  target_link_options(${target} PRIVATE -static-libstdc++ -static-libgcc
                      -Wl,--no-undefined -Wl,-z,defs -Wl,--exclude-libs,ALL
                      "-Wl,--version-script=${exports}")
endfunction()
