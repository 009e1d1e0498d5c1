/* The master's stepping loop in C (freefloat/cosim/stepping/cloop.py builds the plan it runs).
 *
 * One macro step is what Master._advance does in Python: fmi2DoStep of every FMU from t_k to
 * t_k + h, then at t_{k+1} = t0 + (k+1) h the communication point's gets and sets in schedule
 * order (a set gathers its values from y, applies the connection's factor and offset when they
 * are not the identity), a check that every output read is finite, the running sums of
 * squares of the point (the RMS of eq. 28 over every point, however the record is sampled) and,
 * at every `every`-th point, the recorded values of y and u gathered into the next row of the
 * record buffer (freefloat/cosim/recording/recorder.py, bounded: it is written out when full). The
 * same calls with the same values in the same order, so the results are bit-identical to the Python
 * loop (no contraction of x * f + o or s + v * v into an FMA: setup.py compiles with
 * -ffp-contract=off, and t_k is t0 + k * h as in Python).
 *
 * An FMI 3.0 FMU (fmu.fmi3) is called through fmi3DoStep, fmi3GetFloat64 and fmi3SetFloat64:
 * an op's vr then names each array once (n_vr of them) and n is its element count (nValues).
 *
 * The loop stops at the first call that returns more than fmi2Warning, at a non-finite output
 * or at a point to record when the buffer is full, and says which; the Python side turns that
 * into the master's error message, or writes the buffer out and records the point. The GIL is
 * released while it runs: the FMUs' logger callbacks (ctypes) take it back themselves.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <time.h>
#endif

typedef unsigned int ff_vr; /* fmi2ValueReference */
typedef int (*ff_get_real)(void*, const ff_vr*, size_t, double*);
typedef int (*ff_set_real)(void*, const ff_vr*, size_t, const double*);
typedef int (*ff_do_step)(void*, double, double, int);
/* FMI 3.0: fmi3GetFloat64/fmi3SetFloat64 take the variables' vrs (an array once) and the
 * element count; fmi3DoStep returns its flags through pointers (fmi3Boolean is bool). */
typedef int (*ff_get_float64)(void*, const ff_vr*, size_t, double*, size_t);
typedef int (*ff_set_float64)(void*, const ff_vr*, size_t, const double*, size_t);
typedef int (*ff_do_step3)(void*, double, double, _Bool, _Bool*, _Bool*, _Bool*, double*);

/* Mirrored by ctypes Structures in freefloat/cosim/stepping/cloop.py (layout() lets it check). */
typedef struct {
  void* component;
  void* get_real; /* ff_get_real, or ff_get_float64 when fmi3 */
  void* set_real; /* ff_set_real, or ff_set_float64 */
  void* do_step;  /* ff_do_step, or ff_do_step3 */
  int32_t fmi3;   /* 1: an FMI 3.0 instance */
} ff_fmu;

typedef struct {
  int32_t kind; /* 0: get, 1: set */
  int32_t fmu;  /* index into plan.fmus */
  size_t n;
  const ff_vr* vr;
  size_t n_vr;              /* vr's length: n, or for FMI 3.0 the variables holding the n values */
  double* values;           /* n values inside y (get) or u (set) */
  const Py_ssize_t* gather; /* set: the y position of each value */
  const double* factor;     /* set: NULL for the identity */
  const double* offset;
} ff_op;

typedef struct {
  Py_ssize_t n_fmus;
  const ff_fmu* fmus;
  Py_ssize_t n_ops;
  const ff_op* ops;
  const double* y;
  Py_ssize_t ny;
  const double* u;
  Py_ssize_t nu;
  /* The record: rows of n_ry values of y then n_ru of u, at the points k with k % every == 0;
   * fill of capacity rows are used (the Python side empties the buffer). */
  const Py_ssize_t* rec_y;
  Py_ssize_t n_ry;
  const Py_ssize_t* rec_u;
  Py_ssize_t n_ru;
  double* rows;
  Py_ssize_t capacity;
  Py_ssize_t fill;
  Py_ssize_t every;
  /* Running sums of squares: group g sums y[sq_index[i]]^2 for i in [sq_end[g-1], sq_end[g]);
   * sq_last[g] is the last completed point's term, added to sq_sum[g] when the next step
   * starts (a change between steps may still propagate that point again). */
  const Py_ssize_t* sq_index;
  const Py_ssize_t* sq_end;
  Py_ssize_t n_sq;
  double* sq_sum;
  double* sq_last;
  double* seconds; /* NULL, or per FMU the time inside fmi2GetReal, fmi2SetReal, fmi2DoStep */
} ff_plan;

/* A monotonic clock in seconds, for the optional timing of the FMU calls. */
static double now(void) {
#ifdef _WIN32
  LARGE_INTEGER c, f;
  QueryPerformanceCounter(&c);
  QueryPerformanceFrequency(&f);
  return (double)c.QuadPart / (double)f.QuadPart;
#else
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
#endif
}

enum { FF_OK = 0, FF_DO_STEP = 1, FF_GET = 2, FF_SET = 3, FF_NOT_FINITE = 4, FF_FULL = 5 };
enum { FMI2_WARNING = 1, FMI2_TRUE = 1 };

/* The squares of the point just propagated, per group, left to right as the Python loop. */
static void squares(const ff_plan* p) {
  Py_ssize_t i = 0;
  for (Py_ssize_t g = 0; g < p->n_sq; ++g) {
    double s = 0.0;
    for (; i < p->sq_end[g]; ++i) {
      const double v = p->y[p->sq_index[i]];
      s += v * v;
    }
    p->sq_last[g] = s;
  }
}

/* One row of the record from y and u. */
static void record(ff_plan* p) {
  double* row = p->rows + p->fill * (p->n_ry + p->n_ru);
  for (Py_ssize_t i = 0; i < p->n_ry; ++i) row[i] = p->y[p->rec_y[i]];
  for (Py_ssize_t i = 0; i < p->n_ru; ++i) row[p->n_ry + i] = p->u[p->rec_u[i]];
  ++p->fill;
}

/* Steps from point k0 to k1 (k0 < k1). Returns the code; *k_done is the last point completed
 * (FF_FULL: completed but not recorded), *where the FMU (do step) or operation (get, set)
 * that failed, *status its status. */
static int run(ff_plan* p, Py_ssize_t k0, Py_ssize_t k1, double t0, double h, Py_ssize_t* k_done,
               Py_ssize_t* where, int* status) {
  for (Py_ssize_t k = k0; k < k1; ++k) {
    *k_done = k;
    const double t = t0 + (double)k * h;
    for (Py_ssize_t g = 0; g < p->n_sq; ++g) { /* point k is final now */
      p->sq_sum[g] += p->sq_last[g];
      p->sq_last[g] = 0.0;
    }
    for (Py_ssize_t i = 0; i < p->n_fmus; ++i) {
      const ff_fmu* f = &p->fmus[i];
      const double c0 = p->seconds != NULL ? now() : 0.0;
      int s;
      if (f->fmi3) {
        _Bool event = 0, terminate = 0, early = 0;
        double last = 0.0;
        s = ((ff_do_step3)f->do_step)(f->component, t, h, 1, &event, &terminate, &early, &last);
      } else {
        s = ((ff_do_step)f->do_step)(f->component, t, h, FMI2_TRUE);
      }
      if (p->seconds != NULL) p->seconds[3 * i + 2] += now() - c0;
      if (s > FMI2_WARNING) {
        *where = i;
        *status = s;
        return FF_DO_STEP;
      }
    }
    for (Py_ssize_t j = 0; j < p->n_ops; ++j) {
      const ff_op* op = &p->ops[j];
      const ff_fmu* f = &p->fmus[op->fmu];
      int s;
      double c0 = 0.0;
      if (op->kind == 0) {
        if (p->seconds != NULL) c0 = now();
        s = f->fmi3
                ? ((ff_get_float64)f->get_real)(f->component, op->vr, op->n_vr, op->values, op->n)
                : ((ff_get_real)f->get_real)(f->component, op->vr, op->n, op->values);
      } else {
        for (size_t i = 0; i < op->n; ++i) op->values[i] = p->y[op->gather[i]];
        if (op->factor != NULL) {
          for (size_t i = 0; i < op->n; ++i) {
            double v = op->values[i] * op->factor[i];
            op->values[i] = v + op->offset[i];
          }
        }
        if (p->seconds != NULL) c0 = now();
        s = f->fmi3
                ? ((ff_set_float64)f->set_real)(f->component, op->vr, op->n_vr, op->values, op->n)
                : ((ff_set_real)f->set_real)(f->component, op->vr, op->n, op->values);
      }
      if (p->seconds != NULL) p->seconds[3 * op->fmu + op->kind] += now() - c0;
      if (s > FMI2_WARNING) {
        *where = j;
        *status = s;
        return op->kind == 0 ? FF_GET : FF_SET;
      }
    }
    for (Py_ssize_t i = 0; i < p->ny; ++i) {
      if (!isfinite(p->y[i])) {
        *where = i;
        *status = 0;
        return FF_NOT_FINITE;
      }
    }
    squares(p);
    if ((k + 1) % p->every == 0) {
      if (p->fill == p->capacity) {
        *k_done = k + 1;
        return FF_FULL;
      }
      record(p);
    }
  }
  *k_done = k1;
  return FF_OK;
}

static PyObject* advance(PyObject* self, PyObject* args) {
  (void)self;
  Py_ssize_t address, k0, k1;
  double t0, h;
  if (!PyArg_ParseTuple(args, "nnndd:advance", &address, &k0, &k1, &t0, &h)) return NULL;
  ff_plan* plan = (ff_plan*)address;
  if (address == 0 || k0 < 0 || k1 < k0 || plan->every < 1 || plan->fill < 0 ||
      plan->fill > plan->capacity) {
    PyErr_SetString(PyExc_ValueError,
                    "advance: no plan, k1 < k0, k0 < 0, or a record interval or fill out of range");
    return NULL;
  }
  Py_ssize_t k_done = k0, where = -1;
  int status = 0;
  PyThreadState* thread = PyEval_SaveThread();
  const int code = run(plan, k0, k1, t0, h, &k_done, &where, &status);
  PyEval_RestoreThread(thread);
  return Py_BuildValue("(inni)", code, k_done, where, status);
}

/* sizeof and offsets of the structures, for the ctypes side to compare with its own. */
static int put(PyObject* d, const char* key, size_t value) {
  PyObject* v = PyLong_FromSize_t(value);
  const int r = v == NULL ? -1 : PyDict_SetItemString(d, key, v);
  Py_XDECREF(v);
  return r;
}

static PyObject* layout(PyObject* self, PyObject* unused) {
  (void)self;
  (void)unused;
  PyObject* d = PyDict_New();
  if (d == NULL) return NULL;
  if (put(d, "fmu", sizeof(ff_fmu)) || put(d, "op", sizeof(ff_op)) ||
      put(d, "plan", sizeof(ff_plan)) || put(d, "op.n", offsetof(ff_op, n)) ||
      put(d, "op.n_vr", offsetof(ff_op, n_vr)) || put(d, "fmu.fmi3", offsetof(ff_fmu, fmi3)) ||
      put(d, "op.gather", offsetof(ff_op, gather)) ||
      put(d, "op.offset", offsetof(ff_op, offset)) || put(d, "plan.ops", offsetof(ff_plan, ops)) ||
      put(d, "plan.nu", offsetof(ff_plan, nu)) || put(d, "plan.fill", offsetof(ff_plan, fill)) ||
      put(d, "plan.sq_last", offsetof(ff_plan, sq_last)) ||
      put(d, "plan.seconds", offsetof(ff_plan, seconds))) {
    Py_DECREF(d);
    return NULL;
  }
  return d;
}

static PyMethodDef methods[] = {
    {"advance", advance, METH_VARARGS,
     "advance(plan_address, k0, k1, t0, h) -> (code, k_done, where, status)"},
    {"layout", layout, METH_NOARGS, "sizes and offsets of the plan's C structures"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_stepper",
                                    "The master's stepping loop in C.", -1, methods};

PyMODINIT_FUNC PyInit__stepper(void) { return PyModule_Create(&module); }
