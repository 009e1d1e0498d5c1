# The FMI 2.0 and FMI 3.0 co-simulation layer shared by every FMU, and freefloat_add_fmu().
#   FreeFloat::fmi          headers (model.hpp, declarer.hpp, registration.hpp, checks.hpp) +
#                           the table code (validation, GUID, units, the table cache); what
#                           model sources link.
#   freefloat_fmi_runtime   OBJECT library: the extern "C" fmi2* functions and the instance;
#                           freefloat_add_fmu links its objects into every FMU binary.
#   freefloat_fmi3_runtime  OBJECT library: the extern "C" fmi3* functions (DESIGN §19) over the
#                           same instance; in every FMU's FMI 3.0 binary (dist/fmi3/).
#   freefloat_fmi_me_runtime OBJECT library: the same fmi2* functions with those of Model
#                           Exchange, for the plant's dist/me/plant.fmu (DESIGN §19).
#   freefloat_fmi_generator modelDescription.xml / index.html writers; each FMU's generator
#                           is its model objects + src/generator_main.cpp + this library.
set(_ff_fmi_src ${CMAKE_CURRENT_SOURCE_DIR}/src)

add_library(freefloat_fmi STATIC ${_ff_fmi_src}/table.cpp ${_ff_fmi_src}/units.cpp
                          ${_ff_fmi_src}/checks.cpp ${_ff_fmi_src}/parameter_file.cpp
                          ${_ff_fmi_src}/registration.cpp ${_ff_fmi_src}/me_table.cpp)
add_library(FreeFloat::fmi ALIAS freefloat_fmi)
target_include_directories(freefloat_fmi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${_ff_fmi_src})
set_target_properties(freefloat_fmi PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                VISIBILITY_INLINES_HIDDEN ON)

add_library(freefloat_fmi_runtime OBJECT ${_ff_fmi_src}/fmi2Functions.cpp
                                         ${_ff_fmi_src}/instance.cpp ${_ff_fmi_src}/fmu_state.cpp)
target_include_directories(freefloat_fmi_runtime PRIVATE ${_ff_fmi_src})
# The standard's headers, as system headers: they are not ours to make warning-free.
target_include_directories(freefloat_fmi_runtime SYSTEM PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi2)
target_link_libraries(freefloat_fmi_runtime PUBLIC freefloat_fmi)
set_target_properties(freefloat_fmi_runtime PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                        VISIBILITY_INLINES_HIDDEN ON)

add_library(freefloat_fmi3_runtime OBJECT ${_ff_fmi_src}/fmi3Functions.cpp
                                          ${_ff_fmi_src}/fmi3_instance.cpp
                                          ${_ff_fmi_src}/fmi3_view.cpp
                                          ${_ff_fmi_src}/instance.cpp ${_ff_fmi_src}/fmu_state.cpp)
target_include_directories(freefloat_fmi3_runtime PRIVATE ${_ff_fmi_src})
# instance.hpp speaks the FMI 2.0 types (fmi3_instance.hpp converts), so both headers' folders.
target_include_directories(freefloat_fmi3_runtime SYSTEM PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi3
                           ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi2)
target_link_libraries(freefloat_fmi3_runtime PUBLIC freefloat_fmi)
set_target_properties(freefloat_fmi3_runtime PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                         VISIBILITY_INLINES_HIDDEN ON)

# The Model Exchange form of FMI 2.0 (the plant, DESIGN §19): fmi2Functions.cpp with its Model
# Exchange functions.
add_library(freefloat_fmi_me_runtime OBJECT ${_ff_fmi_src}/fmi2Functions.cpp
                                            ${_ff_fmi_src}/instance.cpp ${_ff_fmi_src}/fmu_state.cpp)
target_compile_definitions(freefloat_fmi_me_runtime PRIVATE FF_FMI2_MODEL_EXCHANGE)
target_include_directories(freefloat_fmi_me_runtime PRIVATE ${_ff_fmi_src})
target_include_directories(freefloat_fmi_me_runtime SYSTEM PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi2)
target_link_libraries(freefloat_fmi_me_runtime PUBLIC freefloat_fmi)
set_target_properties(freefloat_fmi_me_runtime PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                           VISIBILITY_INLINES_HIDDEN ON)

add_library(freefloat_fmi_generator STATIC ${_ff_fmi_src}/xml_writer.cpp
                                           ${_ff_fmi_src}/xml3_writer.cpp
                                           ${_ff_fmi_src}/fmi3_view.cpp
                                           ${_ff_fmi_src}/html_writer.cpp)
target_include_directories(freefloat_fmi_generator PUBLIC ${_ff_fmi_src})
set(FREEFLOAT_GENERATOR_MAIN ${_ff_fmi_src}/generator_main.cpp CACHE INTERNAL "")
target_link_libraries(freefloat_fmi_generator PUBLIC freefloat_fmi)

include(FreeFloatFmu)

# The layer's own test FMU (tests/cpp/fmi_probe); added here so that it builds whether or not
# tests/cpp has a CMakeLists.txt. Its CMakeLists.txt guards against being added twice.
if(NOT FREEFLOAT_BINARIES_ONLY AND EXISTS ${PROJECT_SOURCE_DIR}/tests/cpp/fmi_probe/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/cpp/fmi_probe
                   ${PROJECT_BINARY_DIR}/tests/cpp/fmi_probe)
endif()
