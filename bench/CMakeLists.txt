# Benchmark programs (not tests, not part of any FMU): bench/monolithic, the Table 4 closed
# loop of the FMUs' own model classes in one C++ loop without the FMI layer.
foreach(model plant controller adaptation trajectory sensor)
  freefloat_hosted_model(${model})
endforeach()
add_executable(monolithic monolithic.cpp)
target_link_libraries(monolithic PRIVATE fmu_plant_hosted fmu_controller_hosted
                      fmu_adaptation_hosted fmu_trajectory_hosted fmu_sensor_hosted)
set_target_properties(monolithic PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# bench/plant_methods: the plant's method study (fmu/plant/README.md, "Integration").
add_executable(plant_methods plant_methods.cpp)
target_link_libraries(plant_methods PRIVATE fmu_plant_hosted)
set_target_properties(plant_methods PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# bench/fmi_step_cost: one FMU's step cost in its FMI 2.0 and FMI 3.0 forms (bench_fmi3.py),
# reading the model descriptions with the fuzzers' readers.
find_package(EXPAT REQUIRED)
add_executable(fmi_step_cost fmi_step_cost.cpp ${PROJECT_SOURCE_DIR}/tests/fuzz/model_description.cpp
               ${PROJECT_SOURCE_DIR}/tests/fuzz/fmi3_model.cpp)
target_include_directories(fmi_step_cost PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
target_include_directories(fmi_step_cost SYSTEM PRIVATE
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi2
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi3)
target_link_libraries(fmi_step_cost PRIVATE EXPAT::EXPAT ${CMAKE_DL_LIBS})
set_target_properties(fmi_step_cost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
