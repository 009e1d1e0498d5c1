/* Test FMUs that misbehave as a foreign FMU may (tests/py/test_isolate.py): a controller that
 * gives every output a variant consumes as 0 (qdd_cmd[1..7], s, eta, deta[1..6]: it fits every
 * variant) and, in the fmi2DoStep from t = 1 s on, does what MISBEHAVE says:
 *   1 segfault (a write through a null pointer), 2 hang (sleeps for ever), 3 abort();
 *   4 is 1 in fmi2ExitInitializationMode (before the run has a first point).
 * Built once per mode (CMakeLists.txt), FMU_MODEL_IDENTIFIER naming each. With
 * -DFMU_WRITE_MODEL_DESCRIPTION it is the program that writes its modelDescription.xml. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2Functions.h"

#define STR_(x) #x
#define STR(x) STR_(x)
#define N_OUT (7 + 3 * 6)
#define GUID "{0b6f1c2a-7d4e-4f38-9c21-5a3e8d7b6f10}"
#define FAIL_TIME 1.0

typedef struct {
  double qdd[N_OUT];
} Instance;

static void misbehave(void) {
#if MISBEHAVE == 1 || MISBEHAVE == 4
  volatile int* volatile nowhere = NULL;
  *nowhere = 1; /* SIGSEGV */
#elif MISBEHAVE == 2
  for (;;) pause(); /* only a signal ends it: the master's kill */
#elif MISBEHAVE == 3
  abort();
#else
#error "MISBEHAVE must be 1 (segfault), 2 (hang), 3 (abort) or 4 (segfault at initialization)"
#endif
}

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions* cb, fmi2Boolean visible,
                              fmi2Boolean logging) {
  (void)name, (void)resources, (void)cb, (void)visible, (void)logging;
  if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
  return calloc(1, sizeof(Instance));
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  (void)c, (void)h, (void)no_prior;
  if (MISBEHAVE != 4 && t >= FAIL_TIME - 1e-9) misbehave();
  return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= N_OUT) return fmi2Error;
    v[i] = ((Instance*)c)->qdd[vr[i]];
  }
  return fmi2OK;
}

/* Everything else: OK where an importer calls it on the way, an error where it has nothing. */
#define UNUSED(x) (void)(x)

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String s[]) {
  UNUSED(c), UNUSED(on), UNUSED(n), UNUSED(s);
  return fmi2OK;
}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real d,
                               fmi2Boolean e, fmi2Real f) {
  UNUSED(c), UNUSED(a), UNUSED(b), UNUSED(d), UNUSED(e), UNUSED(f);
  return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  UNUSED(c);
  return fmi2OK;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  UNUSED(c);
  if (MISBEHAVE == 4) misbehave();
  return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) {
  UNUSED(c);
  return fmi2OK;
}
fmi2Status fmi2Reset(fmi2Component c) {
  memset(c, 0, sizeof(Instance));
  return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error; /* no input, no parameter */
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(v);
  return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* s) {
  UNUSED(c), UNUSED(s);
  return fmi2Error;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
  UNUSED(c), UNUSED(s);
  return fmi2Error;
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* s) {
  UNUSED(c), UNUSED(s);
  return fmi2Error;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t* n) {
  UNUSED(c), UNUSED(s), UNUSED(n);
  return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
  UNUSED(c), UNUSED(s), UNUSED(b), UNUSED(n);
  return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate* s) {
  UNUSED(c), UNUSED(b), UNUSED(n), UNUSED(s);
  return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
  UNUSED(c), UNUSED(u), UNUSED(nu), UNUSED(z), UNUSED(nz), UNUSED(du), UNUSED(dz);
  return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(n), UNUSED(o), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[]) {
  UNUSED(c), UNUSED(vr), UNUSED(n), UNUSED(o), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) {
  UNUSED(c);
  return fmi2Error;
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status* v) {
  UNUSED(c), UNUSED(k), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real* v) {
  UNUSED(c), UNUSED(k), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer* v) {
  UNUSED(c), UNUSED(k), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean* v) {
  UNUSED(c), UNUSED(k), UNUSED(v);
  return fmi2Error;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String* v) {
  UNUSED(c), UNUSED(k), UNUSED(v);
  return fmi2Error;
}

#ifdef FMU_WRITE_MODEL_DESCRIPTION
int main(int argc, char** argv) {
  FILE* f = argc > 1 ? fopen(argv[1], "w") : stdout;
  if (!f) return 1;
  fprintf(f,
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"%s\" guid=\"%s\"\n"
          "  description=\"outputs 0; misbehaves (mode %d) from t = %g s\"\n"
          "  variableNamingConvention=\"structured\">\n"
          "  <CoSimulation modelIdentifier=\"%s\"/>\n"
          "  <UnitDefinitions>\n"
          "    <Unit name=\"m/s\"><BaseUnit m=\"1\" s=\"-1\"/></Unit>\n"
          "    <Unit name=\"m/s2\"><BaseUnit m=\"1\" s=\"-2\"/></Unit>\n"
          "    <Unit name=\"rad/s\"><BaseUnit rad=\"1\" s=\"-1\"/></Unit>\n"
          "    <Unit name=\"rad/s2\"><BaseUnit rad=\"1\" s=\"-2\"/></Unit>\n"
          "  </UnitDefinitions>\n"
          "  <DefaultExperiment stepSize=\"0.001\"/>\n  <ModelVariables>\n",
          STR(FMU_MODEL_IDENTIFIER), GUID, MISBEHAVE, FAIL_TIME, STR(FMU_MODEL_IDENTIFIER));
  /* value references 0..24: qdd_cmd[1..7], then s, eta, deta[1..6] (linear, then angular) */
  static const char* const arrays[] = {"s", "eta", "deta"};
  static const char* const units[][2] = {{"m/s", "rad/s"}, {"m/s", "rad/s"}, {"m/s2", "rad/s2"}};
  for (int vr = 0; vr < N_OUT; ++vr) {
    const int a = vr < 7 ? -1 : (vr - 7) / 6, i = vr < 7 ? vr : (vr - 7) % 6;
    fprintf(f,
            "    <ScalarVariable name=\"%s[%d]\" valueReference=\"%d\" "
            "causality=\"output\" initial=\"exact\"><Real unit=\"%s\" start=\"0\"/>"
            "</ScalarVariable>\n",
            a < 0 ? "qdd_cmd" : arrays[a], i + 1, vr, a < 0 ? "rad/s2" : units[a][i < 3 ? 0 : 1]);
  }
  fprintf(f, "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
  for (int i = 0; i < N_OUT; ++i)
    fprintf(f, "      <Unknown index=\"%d\" dependencies=\"\"/>\n", i + 1);
  fprintf(f, "    </Outputs>\n  </ModelStructure>\n</fmiModelDescription>\n");
  return fclose(f) == 0 ? 0 : 1;
}
#endif
