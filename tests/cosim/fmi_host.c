/* A minimal FMI 2.0 co-simulation host, not FMPy (tests/cosim/test_hosts.py compiles it).
 *
 * fmi_host BINARY.so MODEL_NAME GUID RESOURCES_URI N_STEPS [STEP_S [INPUTS_FILE]]
 *
 * dlopen the FMU's binary, fmi2Instantiate, setupExperiment, enter/exitInitializationMode,
 * set the inputs of INPUTS_FILE once (lines "R|B|I VALUE_REFERENCE VALUE"), N_STEPS
 * fmi2DoStep of STEP_S (default 0.01 s; stops at the first status above Warning),
 * fmi2Terminate, fmi2FreeInstance, dlclose, return from main. Prints one line
 * "HOST <name> steps=<done> worst_status=<s> errors_logged=<n>"; the FMU's messages of
 * status Warning and worse go to stderr. Exit code 0, or 5 if a call returned an error
 * status (2-4 for a bad command line, binary or instantiation).
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef int fmi2Status;
typedef int fmi2Boolean;
typedef double fmi2Real;
typedef const char *fmi2String;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef struct {
  fmi2CallbackLogger logger;
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*Setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                            fmi2Real);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef unsigned int fmi2ValueReference;
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Boolean *);
#define MAX_INPUTS 512

static int n_errors = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
  (void)env; (void)category;
  if (status >= 3) n_errors++;
  if (status > 0) { /* the message is a printf format (FMI 2.0) */
    char text[4096];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    fprintf(stderr, "[%s] status %d: %s\n", name, status, text);
  }
}

static void *sym(void *lib, const char *name) {
  void *f = dlsym(lib, name);
  if (!f) { fprintf(stderr, "missing symbol %s: %s\n", name, dlerror()); exit(3); }
  return f;
}

int main(int argc, char **argv) {
  if (argc < 6) {
    fprintf(stderr, "usage: %s BINARY.so MODEL_NAME GUID RESOURCES_URI N_STEPS [STEP_S [INPUTS_FILE]]\n", argv[0]);
    return 2;
  }
  const char *binary = argv[1], *name = argv[2], *guid = argv[3], *resources = argv[4];
  int n_steps = atoi(argv[5]);
  double h = argc > 6 ? atof(argv[6]) : 0.01;
  void *lib = dlopen(binary, RTLD_NOW | RTLD_LOCAL);
  if (!lib) { fprintf(stderr, "dlopen %s: %s\n", binary, dlerror()); return 3; }
  Instantiate instantiate = (Instantiate)sym(lib, "fmi2Instantiate");
  Setup setup = (Setup)sym(lib, "fmi2SetupExperiment");
  Simple enter = (Simple)sym(lib, "fmi2EnterInitializationMode");
  Simple exit_init = (Simple)sym(lib, "fmi2ExitInitializationMode");
  DoStep do_step = (DoStep)sym(lib, "fmi2DoStep");
  Simple terminate = (Simple)sym(lib, "fmi2Terminate");
  FreeInstance free_instance = (FreeInstance)sym(lib, "fmi2FreeInstance");
  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  fmi2Component c = instantiate(name, 1 /* fmi2CoSimulation */, guid, resources, &cb, 0, 1);
  if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 4; }
  int worst = 0, s;
  if ((s = setup(c, 0, 0.0, 0.0, 0, 0.0)) > worst) worst = s;
  if ((s = enter(c)) > worst) worst = s;
  if ((s = exit_init(c)) > worst) worst = s;
  /* optional inputs file: lines "R|B|I VR VALUE", set once after initialization */
  if (argc > 7) {
    SetReal set_real = (SetReal)sym(lib, "fmi2SetReal");
    SetBoolean set_boolean = (SetBoolean)sym(lib, "fmi2SetBoolean");
    SetBoolean set_integer = (SetBoolean)sym(lib, "fmi2SetInteger");
    FILE *f = fopen(argv[7], "r");
    if (!f) { fprintf(stderr, "cannot open inputs file %s\n", argv[7]); return 2; }
    char type;
    unsigned int vr;
    double x;
    while (fscanf(f, " %c %u %lf", &type, &vr, &x) == 3) {
      fmi2Real r = x;
      fmi2Boolean b = (int)x;
      if (type == 'R') s = set_real(c, &vr, 1, &r);
      else if (type == 'B') s = set_boolean(c, &vr, 1, &b);
      else s = set_integer(c, &vr, 1, &b);
      if (s > worst) worst = s;
    }
    fclose(f);
  }
  int done = 0;
  for (int k = 0; k < n_steps; k++) {
    s = do_step(c, k * h, h, 1);
    if (s > worst) worst = s;
    if (s > 1) break;
    done++;
  }
  if ((s = terminate(c)) > worst) worst = s;
  free_instance(c);
  dlclose(lib);
  printf("HOST %s steps=%d worst_status=%d errors_logged=%d\n", name, done, worst, n_errors);
  fflush(stdout);
  return worst > 1 ? 5 : 0;
}
