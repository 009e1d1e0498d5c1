# The FMUs' models hosted without the FMI layer: no heap allocation per step (its own binary,
# because alloc_counter.hpp replaces the allocation functions). Not with the sanitizers, whose
# runtime owns malloc.
if(FREEFLOAT_SANITIZE)
  return()
endif()
include(GoogleTest)
foreach(model controller controller_gj adaptation)
  freefloat_hosted_model(${model})
endforeach()
add_executable(models_no_alloc_test test_models_no_alloc.cpp)
target_link_libraries(models_no_alloc_test PRIVATE fmu_controller_hosted fmu_controller_gj_hosted
                      fmu_adaptation_hosted freefloat_dynamics GTest::gtest_main)
gtest_discover_tests(models_no_alloc_test)
