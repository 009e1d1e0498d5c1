/* A minimal controller FMU for FreeFloat (docs/own-fmu.md): FMI 2.0 co-simulation, one
 * C file, no dependency beyond the FMI 2.0 headers.
 *
 * It moves the arm to a posture given relative to the one it starts in, a joint-space PD law
 *     qdd_cmd = -Kp (q - q_goal) - Kd qd,      q_goal = q(first step) + q_offset,
 * evaluated in fmi2DoStep from the inputs of the step's start, so its outputs do not depend
 * on its inputs at the same instant (ModelStructure: dependencies=""). It gives only what the
 * plant must receive (qdd_cmd[1..7]); the variants whose adaptation reads none of the
 * controller's outputs (NoAdaptation) run with it.
 *
 * The same file writes its modelDescription.xml when compiled with
 * -DFMU_WRITE_MODEL_DESCRIPTION as a program (CMakeLists.txt): the variable table below is the
 * one place a port is declared. All of an instance's state is one struct, so the FMU state
 * get/set is a copy. */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define N_JOINTS 7
#define GUID "{6a0d3c8e-3f5b-4b7e-9a51-0c7e5e1d2a01}"

enum {
  IN_Q = 0,
  IN_QD = IN_Q + N_JOINTS,
  OUT_QDD = IN_QD + N_JOINTS,
  PAR_KP = OUT_QDD + N_JOINTS,
  PAR_KD,
  PAR_OFFSET,
  N_VARS = PAR_OFFSET + N_JOINTS
};

typedef struct {
  double v[N_VARS]; /* every variable, by value reference */
  double q_goal[N_JOINTS];
  int started; /* q_goal taken */
} State;

typedef struct {
  State s;
  const fmi2CallbackFunctions* cb;
  char name[64];
} Instance;

static const double START_KP = 25.0, START_KD = 10.0; /* 1/s2, 1/s: critically damped */

/* The logger's message is a printf format (FMI 2.0 §2.1.5): the text goes with '%' doubled,
 * so that an importer that cannot pass arguments (Python's ctypes) reads it as it is. */
static void logf_(Instance* inst, fmi2Status status, const char* fmt, ...) {
  char text[256], format[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  size_t k = 0;
  for (const char* p = text; *p && k + 2 < sizeof format; ++p) {
    if (*p == '%') format[k++] = '%';
    format[k++] = *p;
  }
  format[k] = '\0';
  if (inst->cb && inst->cb->logger)
    inst->cb->logger(inst->cb->componentEnvironment, inst->name, status, "logAll", format);
}

/* ---- the model ---------------------------------------------------------------------------- */

static void step(State* s) {
  if (!s->started) {
    for (int i = 0; i < N_JOINTS; ++i) s->q_goal[i] = s->v[IN_Q + i] + s->v[PAR_OFFSET + i];
    s->started = 1;
  }
  for (int i = 0; i < N_JOINTS; ++i)
    s->v[OUT_QDD + i] =
        -s->v[PAR_KP] * (s->v[IN_Q + i] - s->q_goal[i]) - s->v[PAR_KD] * s->v[IN_QD + i];
}

static void reset(State* s) {
  memset(s, 0, sizeof *s);
  s->v[PAR_KP] = START_KP;
  s->v[PAR_KD] = START_KD;
}

/* ---- FMI 2.0 ------------------------------------------------------------------------------- */

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions* cb, fmi2Boolean visible,
                              fmi2Boolean logging) {
  (void)resources, (void)visible, (void)logging;
  Instance* inst = calloc(1, sizeof *inst);
  if (!inst) return NULL;
  inst->cb = cb;
  snprintf(inst->name, sizeof inst->name, "%s", name ? name : "joint_pd");
  if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) {
    logf_(inst, fmi2Error, "fmi2Instantiate: not this FMU's GUID, or not co-simulation");
    free(inst);
    return NULL;
  }
  reset(&inst->s);
  return inst;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
  (void)c, (void)on, (void)n, (void)cat;
  return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
  (void)c, (void)tol_defined, (void)tol, (void)start, (void)stop_defined, (void)stop;
  return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
fmi2Status fmi2Terminate(fmi2Component c) { return c ? fmi2OK : fmi2Error; }

fmi2Status fmi2Reset(fmi2Component c) {
  reset(&((Instance*)c)->s);
  return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Instance* inst = c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= N_VARS) {
      logf_(inst, fmi2Error, "fmi2GetReal: no variable with value reference %u", vr[i]);
      return fmi2Error;
    }
    v[i] = inst->s.v[vr[i]];
  }
  return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[]) {
  Instance* inst = c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= N_VARS || (vr[i] >= OUT_QDD && vr[i] < PAR_KP)) {
      logf_(inst, fmi2Error, "fmi2SetReal: value reference %u is not an input or parameter", vr[i]);
      return fmi2Error;
    }
    inst->s.v[vr[i]] = v[i];
  }
  return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  (void)t, (void)h, (void)no_prior;
  step(&((Instance*)c)->s);
  return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  State* copy = *state ? *state : malloc(sizeof(State));
  if (!copy) return fmi2Error;
  *copy = ((Instance*)c)->s;
  *state = copy;
  return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  ((Instance*)c)->s = *(State*)state;
  return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
  (void)c;
  free(*state);
  *state = NULL;
  return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
  (void)c, (void)state;
  *size = sizeof(State);
  return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[], size_t size) {
  (void)c;
  if (size < sizeof(State)) return fmi2Error;
  memcpy(out, state, sizeof(State));
  return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size,
                                   fmi2FMUstate* state) {
  if (size != sizeof(State)) return fmi2Error;
  *state = NULL;
  fmi2Status status = fmi2GetFMUstate(c, state); /* allocates */
  if (status == fmi2OK) memcpy(*state, in, sizeof(State));
  return status;
}

/* What this FMU does not have: no Integer, Boolean or String variable, no derivatives. */
#define NOT_SUPPORTED(call)                                             \
  do {                                                                  \
    logf_((Instance*)c, fmi2Error, call ": not supported by this FMU"); \
    return fmi2Error;                                                   \
  } while (0)

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2GetInteger");
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2GetBoolean");
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2GetString");
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2SetInteger");
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2SetBoolean");
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[]) {
  (void)vr, (void)v;
  if (n == 0) return fmi2OK;
  NOT_SUPPORTED("fmi2SetString");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
  (void)u, (void)nu, (void)z, (void)nz, (void)du, (void)dz;
  NOT_SUPPORTED("fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
  (void)vr, (void)n, (void)order, (void)v;
  NOT_SUPPORTED("fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
  (void)vr, (void)n, (void)order, (void)v;
  NOT_SUPPORTED("fmi2GetRealOutputDerivatives");
}
fmi2Status fmi2CancelStep(fmi2Component c) { NOT_SUPPORTED("fmi2CancelStep"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status* v) {
  (void)k, (void)v;
  NOT_SUPPORTED("fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real* v) {
  (void)k, (void)v;
  NOT_SUPPORTED("fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer* v) {
  (void)k, (void)v;
  NOT_SUPPORTED("fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean* v) {
  (void)k, (void)v;
  NOT_SUPPORTED("fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String* v) {
  (void)k, (void)v;
  NOT_SUPPORTED("fmi2GetStringStatus");
}

/* ---- modelDescription.xml, from the table above ------------------------------------------- */
#ifdef FMU_WRITE_MODEL_DESCRIPTION
static void var(FILE* f, const char* name, int i, unsigned vr, const char* attrs,
                const char* real) {
  char full[32];
  snprintf(full, sizeof full, i > 0 ? "%s[%d]" : "%s", name, i);
  fprintf(f,
          "    <ScalarVariable name=\"%s\" valueReference=\"%u\" %s>\n      <Real %s/>\n"
          "    </ScalarVariable>\n",
          full, vr, attrs, real);
}

int main(int argc, char** argv) {
  FILE* f = argc > 1 ? fopen(argv[1], "w") : stdout;
  if (!f) return 1;
  fprintf(f,
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"joint_pd\" guid=\"%s\"\n"
          "  description=\"Joint PD to q(0) + q_offset: qdd_cmd = -Kp (q - q_goal) - Kd qd\"\n"
          "  generationTool=\"examples/controller_c\" variableNamingConvention=\"structured\">\n"
          "  <CoSimulation modelIdentifier=\"joint_pd\" canHandleVariableCommunicationStepSize"
          "=\"true\"\n    canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"/>\n"
          "  <UnitDefinitions>\n"
          "    <Unit name=\"rad\"><BaseUnit rad=\"1\"/></Unit>\n"
          "    <Unit name=\"rad/s\"><BaseUnit rad=\"1\" s=\"-1\"/></Unit>\n"
          "    <Unit name=\"rad/s2\"><BaseUnit rad=\"1\" s=\"-2\"/></Unit>\n"
          "    <Unit name=\"1/s\"><BaseUnit s=\"-1\"/></Unit>\n"
          "    <Unit name=\"1/s2\"><BaseUnit s=\"-2\"/></Unit>\n"
          "  </UnitDefinitions>\n"
          "  <DefaultExperiment stepSize=\"0.001\"/>\n  <ModelVariables>\n",
          GUID);
  for (int i = 1; i <= N_JOINTS; ++i)
    var(f, "q", i, IN_Q + i - 1, "causality=\"input\"", "unit=\"rad\" start=\"0\"");
  for (int i = 1; i <= N_JOINTS; ++i)
    var(f, "qd", i, IN_QD + i - 1, "causality=\"input\"", "unit=\"rad/s\" start=\"0\"");
  for (int i = 1; i <= N_JOINTS; ++i)
    var(f, "qdd_cmd", i, OUT_QDD + i - 1, "causality=\"output\" initial=\"exact\"",
        "unit=\"rad/s2\" start=\"0\"");
  char kp[64], kd[64];
  snprintf(kp, sizeof kp, "unit=\"1/s2\" start=\"%.17g\"", START_KP);
  snprintf(kd, sizeof kd, "unit=\"1/s\" start=\"%.17g\"", START_KD);
  var(f, "Kp", 0, PAR_KP, "causality=\"parameter\" variability=\"tunable\"", kp);
  var(f, "Kd", 0, PAR_KD, "causality=\"parameter\" variability=\"tunable\"", kd);
  for (int i = 1; i <= N_JOINTS; ++i)
    var(f, "q_offset", i, PAR_OFFSET + i - 1, "causality=\"parameter\" variability=\"fixed\"",
        "unit=\"rad\" start=\"0\"");
  fprintf(f, "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
  for (int i = 0; i < N_JOINTS; ++i) /* 1-based indices of qdd_cmd in ModelVariables */
    fprintf(f, "      <Unknown index=\"%d\" dependencies=\"\"/>\n", OUT_QDD + i + 1);
  fprintf(f, "    </Outputs>\n  </ModelStructure>\n</fmiModelDescription>\n");
  return fclose(f) == 0 ? 0 : 1;
}
#endif
