# fmu_runner: one FMU binary alone through an input profile, with state machine, FMU state
# serialization and reset checks (see fmu_runner.cpp). Built in the host build, for the linux64
# binaries, and in the win64 cross build, where tests/py/test_win64_wine.py runs it under Wine.
add_executable(fmu_runner fmu_runner.cpp)
target_include_directories(fmu_runner SYSTEM PRIVATE
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi2)
target_link_libraries(fmu_runner PRIVATE ${CMAKE_DL_LIBS})
