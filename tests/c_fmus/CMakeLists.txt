# Test FMUs from one C file each (build/cmake/FreeFloatCFmu.cmake), into <build>/fmus: foreign
# FMUs that misbehave in fmi2DoStep at t = 1 s, or at initialization (tests/py/test_isolate.py).
include(FreeFloatCFmu)
set(_modes segfault hang abort segfault_at_init)
foreach(k RANGE 3)
  list(GET _modes ${k} mode)
  math(EXPR number "${k} + 1")
  freefloat_add_c_fmu(NAME misbehaving_${mode} SOURCE misbehaving.c
                      OUTPUT_DIR "${PROJECT_BINARY_DIR}/fmus" DEFINITIONS MISBEHAVE=${number})
endforeach()
