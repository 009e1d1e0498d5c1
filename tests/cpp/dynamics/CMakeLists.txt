# Unit tests of the dynamics core (GoogleTest), and the test-only C interface used by the
# Pinocchio oracle in tests/py/test_dynamics_pinocchio.py (built into the build dir only).
include(GoogleTest)

add_executable(dynamics_tests
  test_spatial.cpp test_inertia.cpp test_model.cpp test_crba.cpp test_coriolis.cpp
  test_forward_dynamics.cpp test_jacobian.cpp test_inverted_chain.cpp)
target_link_libraries(dynamics_tests PRIVATE freefloat_dynamics GTest::gtest_main)
gtest_discover_tests(dynamics_tests)

# Replaces the global operator new and malloc, hence its own binary; not with the sanitizers,
# whose runtime owns malloc.
if(NOT FREEFLOAT_SANITIZE)
  add_executable(dynamics_no_alloc_test test_no_alloc.cpp)
  target_link_libraries(dynamics_no_alloc_test PRIVATE freefloat_dynamics GTest::gtest_main)
  gtest_discover_tests(dynamics_no_alloc_test)
endif()

add_library(ffdyn_capi SHARED capi.cpp)
target_link_libraries(ffdyn_capi PRIVATE freefloat_dynamics)
set_target_properties(ffdyn_capi PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
