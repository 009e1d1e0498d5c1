# fmi_fuzz (tests/fuzz/fuzz_main.cpp): random FMI 2.0 call sequences against an FMU binary.
# One ctest `fuzz_<name>` (label `fuzz`) per FMU that freefloat_add_fmu defined anywhere in
# the build (registered at the end of the configuration, so an FMU folder added later is
# covered without naming it here). Sequences per FMU: $FREEFLOAT_FUZZ_SEQUENCES, else 200.
find_package(EXPAT REQUIRED)
add_executable(fmi_fuzz fuzz_main.cpp model_description.cpp)
target_include_directories(fmi_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi2)
target_link_libraries(fmi_fuzz PRIVATE EXPAT::EXPAT ${CMAKE_DL_LIBS})

# fmi3_fuzz (fuzz3_main.cpp): the same for the FMI 3.0 FMUs (DESIGN §19), co-simulation and, for
# the plant, Model Exchange: one ctest `fuzz3_<name>` (label `fuzz`) per dist/fmi3 FMU.
add_executable(fmi3_fuzz fuzz3_main.cpp fmi3_model.cpp)
target_include_directories(fmi3_fuzz SYSTEM PRIVATE
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi3)
target_link_libraries(fmi3_fuzz PRIVATE EXPAT::EXPAT ${CMAKE_DL_LIBS})

# fmi2me_fuzz (fuzz2me_main.cpp): FMI 2.0 Model Exchange sequences, `fuzz_me_<name>` for each
# Model Exchange FMU (the plant, freefloat_add_me_fmu).
add_executable(fmi2me_fuzz fuzz2me_main.cpp model_description.cpp)
target_include_directories(fmi2me_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi2)
target_link_libraries(fmi2me_fuzz PRIVATE EXPAT::EXPAT ${CMAKE_DL_LIBS})

# One ctest <prefix><name> (label `fuzz`) running <exe> on the unzipped layout of each FMU the
# global property <property> lists as "<name>=<stage>".
function(_ff_fuzz_tests property prefix exe)
  get_property(fmus GLOBAL PROPERTY ${property})
  foreach(entry IN LISTS fmus)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 stage)
    add_test(NAME ${prefix}${name} COMMAND ${exe} "${stage}")
    set_tests_properties(${prefix}${name} PROPERTIES LABELS fuzz TIMEOUT 3600)
  endforeach()
endfunction()

function(freefloat_fuzz_every_fmu)
  _ff_fuzz_tests(FREEFLOAT_FMUS fuzz_ fmi_fuzz)
  _ff_fuzz_tests(FREEFLOAT_FMI3_FMUS fuzz3_ fmi3_fuzz)
  _ff_fuzz_tests(FREEFLOAT_ME_FMUS fuzz_me_ fmi2me_fuzz)
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL freefloat_fuzz_every_fmu)
