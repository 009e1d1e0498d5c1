# Unit tests of the dynamics core (GoogleTest), and the test-only C interface used by the
# Pinocchio oracle in tests/py/test_dynamics_pinocchio.py (built into the build dir only).
add_library(ffdyn_capi SHARED capi.cpp)
target_link_libraries(ffdyn_capi PRIVATE freefloat_dynamics)
set_target_properties(ffdyn_capi PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
