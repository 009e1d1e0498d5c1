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

function(freefloat_fuzz_every_fmu)
  get_property(fmus GLOBAL PROPERTY FREEFLOAT_FMUS)
  foreach(entry IN LISTS fmus)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 stage)
    add_test(NAME fuzz_${name} COMMAND fmi_fuzz "${stage}")
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 3600)
  endforeach()
  get_property(fmus3 GLOBAL PROPERTY FREEFLOAT_FMI3_FMUS)
  foreach(entry IN LISTS fmus3)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 stage)
    add_test(NAME fuzz3_${name} COMMAND fmi3_fuzz "${stage}")
    set_tests_properties(fuzz3_${name} PROPERTIES LABELS fuzz TIMEOUT 3600)
  endforeach()
  get_property(fmus_me GLOBAL PROPERTY FREEFLOAT_ME_FMUS)
  foreach(entry IN LISTS fmus_me)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 stage)
    add_test(NAME fuzz_me_${name} COMMAND fmi2me_fuzz "${stage}")
    set_tests_properties(fuzz_me_${name} PROPERTIES LABELS fuzz TIMEOUT 3600)
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL freefloat_fuzz_every_fmu)
