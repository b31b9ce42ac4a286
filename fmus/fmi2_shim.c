/* The FMU binary of Plant.fmu, Controller.fmu and Planner.fmu: a thin FMI 2.0 front of
 * pythonfmu's export library, which makes process exit safe in any host.
 *
 * `pushrec fmu build` compiles this file into binaries/linux64/<Unit>.so and ships
 * pythonfmu's own library beside it as binaries/linux64/<Unit>_pythonfmu.so. Every fmi2
 * function is forwarded unchanged. Three things are added (docs/fmu.md, "Clean shutdown"):
 *
 * 1. Before the first fmi2Instantiate, if no Python interpreter runs in the process (a C
 *    host), this front starts one (Py_InitializeEx(0)) and never finalizes it. pythonfmu
 *    then sees a running interpreter and does not finalize it either: its Py_Finalize at
 *    process exit ran after the C++ static destructors of native extensions (CasADi's
 *    ~BinarySX segfault). libpython is taken from the process (LD_PRELOAD) or, failing
 *    that, loaded here by its soname (PUSHREC_LIBPYTHON overrides it).
 * 2. A failed step returns fmi2Error, not pythonfmu's fmi2Discard (see fmi2DoStep); the
 *    FMU's messages reach the host's logger as text, and errors reach stderr when the
 *    host's logging is off (front_logger).
 * 3. After loading pythonfmu's library, an exit handler is registered that resets
 *    pythonfmu's interpreter holder (finalizePythonInterpreter) while it is still alive:
 *    pythonfmu resets it again from its library destructor, after the C++ static
 *    destructor has already released it (a use-after-free: the host aborts with "double
 *    free" or valgrind reports the invalid read). Reset once before, both later resets see
 *    an empty holder.
 *
 * Nothing here depends on Python headers: the few Python C API functions are looked up
 * with dlsym. Errors before pythonfmu is loaded go to the host's logger (status Fatal).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef int fmi2Status; /* 0 OK ... 3 Error, 4 Fatal */
typedef int fmi2Type;
typedef int fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef struct {
  fmi2CallbackLogger logger;
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#ifndef PUSHREC_LIBPYTHON_SONAME
#define PUSHREC_LIBPYTHON_SONAME "libpython3.11.so.1.0"
#endif

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static void *inner = NULL; /* pythonfmu's export library */
static char error[4608] = "";

static void reset_pythonfmu_state(void) {
  void (*reset)(void) = (void (*)(void))dlsym(inner, "finalizePythonInterpreter");
  if (reset) reset();
}

static int start_python(void) {
  int (*is_initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
  if (!is_initialized) {
    const char *soname = getenv("PUSHREC_LIBPYTHON");
    if (!soname || !*soname) soname = PUSHREC_LIBPYTHON_SONAME;
    if (!dlopen(soname, RTLD_NOW | RTLD_GLOBAL)) {
      snprintf(error, sizeof error,
               "cannot load %s (%s): set LD_PRELOAD (or PUSHREC_LIBPYTHON) to the libpython "
               "that `pushrec fmu build` prints", soname, dlerror());
      return -1;
    }
    is_initialized = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
  }
  void (*initialize)(int) = (void (*)(int))dlsym(RTLD_DEFAULT, "Py_InitializeEx");
  void *(*save_thread)(void) = (void *(*)(void))dlsym(RTLD_DEFAULT, "PyEval_SaveThread");
  if (!is_initialized || !initialize || !save_thread) {
    snprintf(error, sizeof error, "the loaded libpython lacks the Python C API");
    return -1;
  }
  if (!is_initialized()) {
    initialize(0); /* no signal handlers: the host keeps its own */
    save_thread(); /* release the GIL; pythonfmu takes it per call */
  }
  return 0;
}

static int load_inner(void) {
  if (inner) return 0;
  Dl_info info;
  if (!dladdr((void *)&load_inner, &info) || !info.dli_fname) {
    snprintf(error, sizeof error, "cannot locate this FMU binary (dladdr failed)");
    return -1;
  }
  char path[4096];
  size_t n = strlen(info.dli_fname);
  if (n < 4 || n + 16 > sizeof path || strcmp(info.dli_fname + n - 3, ".so") != 0) {
    snprintf(error, sizeof error, "unexpected FMU binary name %s", info.dli_fname);
    return -1;
  }
  memcpy(path, info.dli_fname, n - 3);
  strcpy(path + n - 3, "_pythonfmu.so");
  if (start_python() != 0) return -1;
  inner = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!inner) {
    snprintf(error, sizeof error, "cannot load %s: %s", path, dlerror());
    return -1;
  }
  atexit(reset_pythonfmu_state); /* runs before pythonfmu's static destructors */
  return 0;
}

static void *fn(const char *name) {
  if (!inner) return NULL;
  return dlsym(inner, name);
}

/* ------------------------------------------------------------ forwarded functions */
#define FORWARD(ret, name, params, args, fail)                        \
  EXPORT ret name params {                                            \
    ret(*f) params = (ret(*) params)fn(#name);                        \
    return f ? f args : (fail);                                       \
  }

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

/* One per instance: the host's callbacks and logging switch, behind our logger. */
typedef struct Front {
  fmi2CallbackFunctions host, inner;
  int host_logging;
  fmi2Component c;
  struct Front *next;
  /* The signals' values (pushrec_fast_alloc), shared with the Python adapter, and per
   * value reference its slot (pushrec_fast_map): -1 none, else (index << 1) | is_input. */
  void *block;
  double *real;
  int *ints;
  size_t n_real, n_int, n_vr;
  int *real_slot, *int_slot;
  int fast; /* 1: get/set of mapped signals served here, without entering Python */
  struct Retired *retired; /* blocks of instances before an fmi2Reset, freed with this one */
} Front;
typedef struct Retired {
  void *block;
  int *real_slot, *int_slot;
  struct Retired *next;
} Retired;
static Front *fronts = NULL;
static __thread Front *pending = NULL; /* the instance whose fmi2Instantiate runs */

/* pythonfmu passes its text as the format string. It goes on as the format string (hosts
 * that do not format, e.g. a plain ctypes callback, get the text), with each '%' doubled
 * (hosts that format get the text too). With the host's logging off, errors still reach
 * stderr: a failure is never silent. */
static void host_log(const fmi2CallbackFunctions *host, fmi2String name, fmi2Status status,
                     fmi2String category, const char *text) {
  size_t n = 0, percents = 0;
  for (; text[n]; n++) percents += text[n] == '%';
  char *escaped = percents ? (char *)malloc(n + percents + 1) : NULL;
  if (escaped) {
    char *o = escaped;
    for (const char *c = text; *c; c++) {
      *o++ = *c;
      if (*c == '%') *o++ = '%';
    }
    *o = 0;
  }
  host->logger(host->componentEnvironment, name, status, category,
               escaped ? escaped : (percents ? "(a message with %% lost: out of memory)" : text));
  free(escaped);
}

static void front_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                         fmi2String category, fmi2String message, ...) {
  Front *f = (Front *)env;
  const char *text = message ? message : "";
  if (f && f->host_logging && f->host.logger)
    host_log(&f->host, name, status, category, text);
  else if (status >= 3)
    fprintf(stderr, "[%s] %s\n", name ? name : "FMU", text);
}

static Front *front_of(fmi2Component c) {
  for (Front *f = fronts; f; f = f->next)
    if (f->c == c) return f;
  return NULL;
}


/* ---------------------------------------------------- the signals' fast get and set
 * The adapters (pushrec_cosim.cosim.adapter) keep their Real, Integer and Boolean inputs
 * and outputs in one block allocated here while their instance is created (the
 * fmi2Instantiate in progress on this thread) and tell which value reference is where.
 * A get or set whose value references are all mapped signals (a set: all inputs, Reals
 * all finite) is served from the block without entering Python; any other call (a
 * parameter, a String, a non-finite Real that the adapter must refuse and log) goes to
 * pythonfmu as before. */
static void free_fast(Front *f) {
  f->fast = 0;
  free(f->block);
  free(f->real_slot);
  free(f->int_slot);
  f->block = NULL;
  f->real_slot = f->int_slot = NULL;
  while (f->retired) {
    Retired *r = f->retired;
    f->retired = r->next;
    free(r->block);
    free(r->real_slot);
    free(r->int_slot);
    free(r);
  }
}

/* fmi2Reset: pythonfmu creates the Python instance anew, which maps a new block; the old
 * one is kept until the instance is freed (the old Python object may still hold views). */
static void retire_fast(Front *f) {
  f->fast = 0;
  if (!f->block) return;
  Retired *r = (Retired *)malloc(sizeof(Retired));
  if (!r) return; /* keep it in place: the new adapter then keeps its own arrays */
  r->block = f->block;
  r->real_slot = f->real_slot;
  r->int_slot = f->int_slot;
  r->next = f->retired;
  f->retired = r;
  f->block = NULL;
  f->real_slot = f->int_slot = NULL;
}

/* The block of the instance being created: n_real doubles, then n_int ints; NULL when no
 * instance is being created on this thread (the adapter then keeps its own arrays). */
EXPORT void *pushrec_fast_alloc(size_t n_real, size_t n_int) {
  Front *f = pending;
  if (!f || f->block) return NULL;
  f->block = calloc(n_real * sizeof(double) + n_int * sizeof(int) + 1, 1);
  if (!f->block) return NULL;
  f->real = (double *)f->block;
  f->ints = (int *)(f->real + n_real);
  f->n_real = n_real;
  f->n_int = n_int;
  return f->block;
}

/* The slots of value references 0 .. n_vr - 1 (copied); 0 on success. */
EXPORT int pushrec_fast_map(size_t n_vr, const int *real_slot, const int *int_slot) {
  Front *f = pending;
  if (!f || !f->block) return -1;
  f->real_slot = (int *)malloc((n_vr + 1) * sizeof(int));
  f->int_slot = (int *)malloc((n_vr + 1) * sizeof(int));
  if (!f->real_slot || !f->int_slot) {
    free_fast(f);
    return -1;
  }
  memcpy(f->real_slot, real_slot, n_vr * sizeof(int));
  memcpy(f->int_slot, int_slot, n_vr * sizeof(int));
  f->n_vr = n_vr;
  f->fast = 1;
  return 0;
}

static Front *fast_of(fmi2Component c) {
  pthread_mutex_lock(&lock);
  Front *f = front_of(c);
  pthread_mutex_unlock(&lock);
  return f && f->fast ? f : NULL;
}

/* After a Fatal status: no more get/set served from the block. */
static void fast_off(fmi2Component c) {
  Front *f = fast_of(c);
  if (f) f->fast = 0;
}

/* 1 if every vr has a slot (an input's, for a set) within n values. */
static int all_mapped(const Front *f, const int *slots, const fmi2ValueReference vr[],
                      size_t n, size_t n_values, int setting) {
  for (size_t i = 0; i < n; i++) {
    if (vr[i] >= f->n_vr) return 0;
    int s = slots[vr[i]];
    if (s < 0 || (size_t)(s >> 1) >= n_values || (setting && !(s & 1))) return 0;
  }
  return 1;
}

static int fast_get_real(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2Real v[]) {
  Front *f = fast_of(c);
  if (!f || !all_mapped(f, f->real_slot, vr, n, f->n_real, 0)) return 0;
  for (size_t i = 0; i < n; i++) v[i] = f->real[f->real_slot[vr[i]] >> 1];
  return 1;
}

static int fast_set_real(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2Real v[]) {
  Front *f = fast_of(c);
  if (!f || !all_mapped(f, f->real_slot, vr, n, f->n_real, 1)) return 0;
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0; /* the adapter refuses it and logs why */
  for (size_t i = 0; i < n; i++) f->real[f->real_slot[vr[i]] >> 1] = v[i];
  return 1;
}

static int fast_get_int(fmi2Component c, const fmi2ValueReference vr[], size_t n, int v[]) {
  Front *f = fast_of(c);
  if (!f || !all_mapped(f, f->int_slot, vr, n, f->n_int, 0)) return 0;
  for (size_t i = 0; i < n; i++) v[i] = f->ints[f->int_slot[vr[i]] >> 1];
  return 1;
}

static int fast_set_int(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                        const int v[], int boolean) {
  Front *f = fast_of(c);
  if (!f || !all_mapped(f, f->int_slot, vr, n, f->n_int, 1)) return 0;
  for (size_t i = 0; i < n; i++)
    f->ints[f->int_slot[vr[i]] >> 1] = boolean ? (v[i] != 0) : v[i];
  return 1;
}

#define FAST(name, type, qualifier, fast_call)                                            \
  EXPORT fmi2Status name(fmi2Component c, const fmi2ValueReference vr[], size_t n,         \
                         qualifier type v[]) {                                             \
    if (fast_call) return 0;                                                               \
    fmi2Status (*f)(fmi2Component, const fmi2ValueReference[], size_t, qualifier type[]) = \
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference[], size_t,                 \
                       qualifier type[]))fn(#name);                                        \
    fmi2Status s = f ? f(c, vr, n, v) : 3;                                                 \
    if (s == 4) fast_off(c); /* pythonfmu dropped the Python instance */                  \
    return s;                                                                              \
  }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources,
                                     const fmi2CallbackFunctions *callbacks,
                                     fmi2Boolean visible, fmi2Boolean logging_on) {
  pthread_mutex_lock(&lock);
  int ok = load_inner() == 0;
  pthread_mutex_unlock(&lock);
  fmi2Component (*f)(fmi2String, fmi2Type, fmi2String, fmi2String,
                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) =
      (fmi2Component(*)(fmi2String, fmi2Type, fmi2String, fmi2String,
                        const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean))
          fn("fmi2Instantiate");
  Front *front = ok && f ? (Front *)calloc(1, sizeof(Front)) : NULL;
  if (!front) {
    if (!*error) snprintf(error, sizeof error, "cannot instantiate (out of memory)");
    if (callbacks && callbacks->logger && logging_on)
      host_log(callbacks, name, 4, "logStatusFatal", error);
    else
      fprintf(stderr, "[%s] %s\n", name ? name : "FMU", error);
    return NULL;
  }
  if (callbacks) front->host = *callbacks;
  front->host_logging = logging_on;
  front->inner = front->host;
  front->inner.logger = front_logger;
  front->inner.componentEnvironment = front;
  pending = front; /* the adapter's __init__ maps its signals (pushrec_fast_*) */
  front->c = f(name, type, guid, resources, &front->inner, visible, 1);
  pending = NULL;
  if (!front->c) {
    free_fast(front);
    free(front);
    return NULL;
  }
  pthread_mutex_lock(&lock);
  front->next = fronts;
  fronts = front;
  pthread_mutex_unlock(&lock);
  return front->c;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
  void (*f)(fmi2Component) = (void (*)(fmi2Component))fn("fmi2FreeInstance");
  if (f) f(c);
  pthread_mutex_lock(&lock);
  for (Front **p = &fronts; *p; p = &(*p)->next) {
    if ((*p)->c == c) {
      Front *dead = *p;
      *p = dead->next;
      free_fast(dead);
      free(dead);
      break;
    }
  }
  pthread_mutex_unlock(&lock);
}

/* The host's switch is kept here; pythonfmu keeps logging to us (errors reach stderr). */
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String categories[]) {
  fmi2Status (*f)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]) =
      (fmi2Status(*)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]))fn(
          "fmi2SetDebugLogging");
  if (!f) return 3;
  pthread_mutex_lock(&lock);
  Front *front = front_of(c);
  if (front) front->host_logging = on;
  pthread_mutex_unlock(&lock);
  return on ? f(c, on, n, categories) : f(c, 1, 0, NULL);
}

FORWARD(fmi2Status, fmi2SetupExperiment,
        (fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0, fmi2Boolean stop_on,
         fmi2Real t1),
        (c, tol_on, tol, t0, stop_on, t1), 3)
FORWARD(fmi2Status, fmi2EnterInitializationMode, (fmi2Component c), (c), 3)
FORWARD(fmi2Status, fmi2ExitInitializationMode, (fmi2Component c), (c), 3)
FORWARD(fmi2Status, fmi2Terminate, (fmi2Component c), (c), 3)
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  fmi2Status (*f)(fmi2Component) = (fmi2Status(*)(fmi2Component))fn("fmi2Reset");
  if (!f) return 3;
  pthread_mutex_lock(&lock);
  Front *front = front_of(c);
  pthread_mutex_unlock(&lock);
  if (front) retire_fast(front);
  pending = front; /* the new Python instance maps its signals */
  fmi2Status s = f(c);
  pending = NULL;
  return s;
}
FAST(fmi2GetReal, fmi2Real, , fast_get_real(c, vr, n, v))
FAST(fmi2GetInteger, fmi2Integer, , fast_get_int(c, vr, n, v))
FAST(fmi2GetBoolean, fmi2Boolean, , fast_get_int(c, vr, n, v))
FORWARD(fmi2Status, fmi2GetString,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]),
        (c, vr, n, v), 3)
FAST(fmi2SetReal, fmi2Real, const, fast_set_real(c, vr, n, v))
FAST(fmi2SetInteger, fmi2Integer, const, fast_set_int(c, vr, n, v, 0))
FAST(fmi2SetBoolean, fmi2Boolean, const, fast_set_int(c, vr, n, v, 1))
FORWARD(fmi2Status, fmi2SetString,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),
        (c, vr, n, v), 3)
FORWARD(fmi2Status, fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s), 3)
FORWARD(fmi2Status, fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s), 3)
FORWARD(fmi2Status, fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s), 3)
FORWARD(fmi2Status, fmi2SerializedFMUstateSize,
        (fmi2Component c, fmi2FMUstate s, size_t *size), (c, s, size), 3)
FORWARD(fmi2Status, fmi2SerializeFMUstate,
        (fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size), (c, s, bytes, size),
        3)
FORWARD(fmi2Status, fmi2DeSerializeFMUstate,
        (fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s),
        (c, bytes, size, s), 3)
FORWARD(fmi2Status, fmi2GetDirectionalDerivative,
        (fmi2Component c, const fmi2ValueReference unknown[], size_t nu,
         const fmi2ValueReference known[], size_t nk, const fmi2Real dv_known[],
         fmi2Real dv_unknown[]),
        (c, unknown, nu, known, nk, dv_known, dv_unknown), 3)
FORWARD(fmi2Status, fmi2SetRealInputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],
         const fmi2Real v[]),
        (c, vr, n, order, v), 3)
FORWARD(fmi2Status, fmi2GetRealOutputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],
         fmi2Real v[]),
        (c, vr, n, order, v), 3)
/* pythonfmu answers a failed step (do_step returned False, the reason logged with status
 * Error) with fmi2Discard, which FMPy's simulate_fmu and other masters take as "stop
 * quietly"; the step failed: fmi2Error. */
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  fmi2Status (*f)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) =
      (fmi2Status(*)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))fn("fmi2DoStep");
  if (!f) return 3;
  fmi2Status s = f(c, t, h, no_prior);
  if (s == 4) fast_off(c); /* pythonfmu has dropped the Python instance */
  return s == 2 ? 3 : s;
}
FORWARD(fmi2Status, fmi2CancelStep, (fmi2Component c), (c), 3)
FORWARD(fmi2Status, fmi2GetStatus, (fmi2Component c, fmi2StatusKind k, fmi2Status *v),
        (c, k, v), 3)
FORWARD(fmi2Status, fmi2GetRealStatus, (fmi2Component c, fmi2StatusKind k, fmi2Real *v),
        (c, k, v), 3)
FORWARD(fmi2Status, fmi2GetIntegerStatus, (fmi2Component c, fmi2StatusKind k, fmi2Integer *v),
        (c, k, v), 3)
FORWARD(fmi2Status, fmi2GetBooleanStatus, (fmi2Component c, fmi2StatusKind k, fmi2Boolean *v),
        (c, k, v), 3)
FORWARD(fmi2Status, fmi2GetStringStatus, (fmi2Component c, fmi2StatusKind k, fmi2String *v),
        (c, k, v), 3)
