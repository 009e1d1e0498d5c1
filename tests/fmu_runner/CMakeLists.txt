# fmu_runner: one FMU binary alone through an input profile, with state machine, FMU state
# serialization and reset checks (see fmu_runner.cpp); fmu_runner3 the same for an FMI 3.0
# binary (fmu_runner3.cpp). Built in the host build, for the linux64 / x86_64-linux binaries,
# and in the win64 cross build, where tests/py/test_win64_wine.py and
# tests/py/test_win64_wine_fmi3.py run them under Wine.
add_executable(fmu_runner fmu_runner.cpp)
target_include_directories(fmu_runner SYSTEM PRIVATE
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi2)
target_link_libraries(fmu_runner PRIVATE ${CMAKE_DL_LIBS})
add_executable(fmu_runner3 fmu_runner3.cpp)
target_include_directories(fmu_runner3 SYSTEM PRIVATE
                           ${PROJECT_SOURCE_DIR}/fmu/common/third_party/fmi3)
target_link_libraries(fmu_runner3 PRIVATE ${CMAKE_DL_LIBS})
if(CMAKE_CROSSCOMPILING)
  # Built on request of the host build (freefloat_win64_runner), not with the win64 binaries.
  set_target_properties(fmu_runner fmu_runner3 PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
