/* fmi_driver: drives a packaged FMI 2.0 Co-Simulation (and Model Exchange) binary through its
 * real C ABI.
 *
 * Modes
 *   fmi_driver matrix      key=value...   misuse matrix, one line per case:
 *                                          "CASE <name> PASS|FAIL|SKIP <detail>"
 *   fmi_driver concurrency key=value...   N instances in N threads vs one alone:
 *                                          "CONCURRENCY PASS|FAIL <detail>"
 *   fmi_driver cosim       key=value...   two FMUs coupled at a fixed step (the plant so=,
 *                                          the controller so2=), one line per step:
 *                                          "COSIM <k> <t> <out1 values, %.17g>"
 * Small and dependency-free so that it runs under valgrind (memcheck) with zero errors.
 * Portable: POSIX (dlopen, fork per case) and Windows (LoadLibrary; built with mingw-w64 and
 * run under wine by tests/python/test_windows.py), see the platform layer below.
 * The FMI 2.0 C types below are declared here from the standard (FMI 2.0.x, sec. 2.1),
 * the expected statuses follow the standard's state tables (secs. 4.2.4, 3.2.3) and issue 3.
 * The keys are written by tests/python/fmu_info.py from the FMU's modelDescription.xml. */
#define _GNU_SOURCE
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf (%zu, %.17g) as on Linux, not msvcrt's */
#include <windows.h>
#else
#include <dlfcn.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#endif
#include <math.h>
#include <pthread.h> /* on Windows: mingw-w64's winpthreads, linked statically */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- platform layer: load a library, find a symbol, its last error ---- */
#ifdef _WIN32
static void *lib_open(const char *path) { return (void *)LoadLibraryA(path); }
static void *lib_sym(void *h, const char *name) { return (void *)GetProcAddress((HMODULE)h, name); }
static const char *lib_error(void) {
    static char buf[64];
    snprintf(buf, sizeof buf, "Windows error %lu", (unsigned long)GetLastError());
    return buf;
}
#define strtok_r strtok_s /* same contract */
#else
static void *lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(void *h, const char *name) { return dlsym(h, name); }
static const char *lib_error(void) { return dlerror(); }
#endif

/* ---- FMI 2.0 types (platform "default") ---- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

/* ---- the binary's entry points ---- */
static struct {
    const char *(*GetTypesPlatform)(void);
    const char *(*GetVersion)(void);
    fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]);
    fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*CancelStep)(fmi2Component);
    fmi2Status (*GetRealStatus)(fmi2Component, const fmi2StatusKind, fmi2Real *);
    /* Model Exchange (loaded when the FMU declares it) */
    fmi2Status (*EnterEventMode)(fmi2Component);
    fmi2Status (*NewDiscreteStates)(fmi2Component, fmi2EventInfo *);
    fmi2Status (*EnterContinuousTimeMode)(fmi2Component);
    fmi2Status (*CompletedIntegratorStep)(fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *);
    fmi2Status (*SetTime)(fmi2Component, fmi2Real);
    fmi2Status (*SetContinuousStates)(fmi2Component, const fmi2Real[], size_t);
    fmi2Status (*GetDerivatives)(fmi2Component, fmi2Real[], size_t);
    fmi2Status (*GetEventIndicators)(fmi2Component, fmi2Real[], size_t);
    fmi2Status (*GetContinuousStates)(fmi2Component, fmi2Real[], size_t);
    fmi2Status (*GetNominalsOfContinuousStates)(fmi2Component, fmi2Real[], size_t);
    fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]);
    fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                          const fmi2Real[]);
    fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                           fmi2Real[]);
} F;

static int cfg_me; /* the FMU declares ModelExchange: a key=value argument, below */

static int load(const char *so) {
    void *h = lib_open(so);
    if (!h) {
        fprintf(stderr, "loading %s: %s\n", so, lib_error());
        return 0;
    }
#define SYM(n)                                                       \
    do {                                                             \
        *(void **)(&F.n) = lib_sym(h, "fmi2" #n);                    \
        if (!F.n) {                                                  \
            fprintf(stderr, "missing symbol fmi2%s in %s\n", #n, so); \
            return 0;                                                \
        }                                                            \
    } while (0)
    SYM(GetTypesPlatform); SYM(GetVersion); SYM(SetDebugLogging); SYM(Instantiate);
    SYM(FreeInstance); SYM(SetupExperiment); SYM(EnterInitializationMode);
    SYM(ExitInitializationMode); SYM(Terminate); SYM(Reset); SYM(GetReal); SYM(GetInteger);
    SYM(GetBoolean); SYM(GetString); SYM(SetReal); SYM(SetInteger); SYM(SetBoolean);
    SYM(SetString); SYM(GetFMUstate); SYM(SetFMUstate); SYM(FreeFMUstate);
    SYM(SerializedFMUstateSize); SYM(SerializeFMUstate); SYM(DeSerializeFMUstate);
    SYM(DoStep); SYM(CancelStep); SYM(GetRealStatus);
    if (cfg_me) {
        SYM(EnterEventMode); SYM(NewDiscreteStates); SYM(EnterContinuousTimeMode);
        SYM(CompletedIntegratorStep); SYM(SetTime); SYM(SetContinuousStates); SYM(GetDerivatives);
        SYM(GetEventIndicators); SYM(GetContinuousStates); SYM(GetNominalsOfContinuousStates);
    }
    SYM(GetDirectionalDerivative); SYM(SetRealInputDerivatives); SYM(GetRealOutputDerivatives);
#undef SYM
    /* the handle is kept open for the process' lifetime (no dlclose/FreeLibrary) */
    return 1;
}

/* ---- configuration (key=value arguments) ---- */
#define MAXV 512
typedef struct { fmi2ValueReference v[MAXV]; size_t n; } VrList;
static const char *cfg_so, *cfg_guid = "", *cfg_res = "";
static int cfg_case_timeout = 30; /* s, per case */
static int cfg_me = 0, cfg_can_state = 0, cfg_can_serialize = 0, cfg_steps = 50, cfg_threads = 8;
/* providesDirectionalDerivative, canInterpolateInputs, maxOutputDerivativeOrder */
static int cfg_dd = 0, cfg_interp = 0, cfg_out_order = 0;
static double cfg_h = 1e-3, cfg_start = 0.0, cfg_amp = 0.1;
static int cfg_nx = 0, cfg_ni = 0; /* Model Exchange: continuous states, event indicators */
static VrList real_out, real_in, real_fixed, real_tunable, real_only, int_only, bool_only, str_only;
static VrList int_in, bool_in, str_in;
static fmi2ValueReference cfg_unknown = 4000000000u;
static const char *cfg_categories[64];
static size_t cfg_ncat = 0;
static char cfg_cat_buf[4096];

static void parse_list(VrList *l, const char *s) {
    l->n = 0;
    while (*s && l->n < MAXV) {
        char *end;
        unsigned long v = strtoul(s, &end, 10);
        if (end == s) break;
        l->v[l->n++] = (fmi2ValueReference)v;
        s = (*end == ',') ? end + 1 : end;
    }
}

static int parse_arg(const char *a) {
    const char *eq = strchr(a, '=');
    if (!eq) return 0;
    size_t k = (size_t)(eq - a);
    const char *v = eq + 1;
#define KEY(name) (k == strlen(name) && strncmp(a, name, k) == 0)
    if (KEY("so")) cfg_so = v;
    else if (KEY("guid")) cfg_guid = v;
    else if (KEY("res")) cfg_res = v;
    else if (KEY("me")) cfg_me = atoi(v);
    else if (KEY("nx")) cfg_nx = atoi(v);
    else if (KEY("ni")) cfg_ni = atoi(v);
    else if (KEY("can_state")) cfg_can_state = atoi(v);
    else if (KEY("can_serialize")) cfg_can_serialize = atoi(v);
    else if (KEY("dd")) cfg_dd = atoi(v);
    else if (KEY("interp")) cfg_interp = atoi(v);
    else if (KEY("out_order")) cfg_out_order = atoi(v);
    else if (KEY("steps")) cfg_steps = atoi(v);
    else if (KEY("threads")) cfg_threads = atoi(v);
    else if (KEY("case_timeout")) cfg_case_timeout = atoi(v);
    else if (KEY("h")) cfg_h = atof(v);
    else if (KEY("start")) cfg_start = atof(v);
    else if (KEY("amp")) cfg_amp = atof(v);
    else if (KEY("unknown")) cfg_unknown = (fmi2ValueReference)strtoul(v, NULL, 10);
    else if (KEY("real_out")) parse_list(&real_out, v);
    else if (KEY("real_in")) parse_list(&real_in, v);
    else if (KEY("real_fixed")) parse_list(&real_fixed, v);
    else if (KEY("real_tunable")) parse_list(&real_tunable, v);
    else if (KEY("real_only")) parse_list(&real_only, v);
    else if (KEY("int_only")) parse_list(&int_only, v);
    else if (KEY("bool_only")) parse_list(&bool_only, v);
    else if (KEY("str_only")) parse_list(&str_only, v);
    else if (KEY("int_in")) parse_list(&int_in, v);
    else if (KEY("bool_in")) parse_list(&bool_in, v);
    else if (KEY("str_in")) parse_list(&str_in, v);
    else if (KEY("categories")) {
        snprintf(cfg_cat_buf, sizeof cfg_cat_buf, "%s", v);
        char *save = NULL;
        for (char *t = strtok_r(cfg_cat_buf, ",", &save); t && cfg_ncat < 64; t = strtok_r(NULL, ",", &save))
            cfg_categories[cfg_ncat++] = t;
    } else return 0;
#undef KEY
    return 1;
}

/* ---- logger: counts messages per instance environment ---- */
typedef struct {
    int n_msgs;
    int n_errors; /* messages with status >= fmi2Error */
    char last[1024];
} Env;
static int g_unsafe_format = 0; /* messages whose format string is not "%s" and has a conversion */
static char g_unsafe_example[256];

static void logger(fmi2ComponentEnvironment e, fmi2String name, fmi2Status st, fmi2String cat, fmi2String msg, ...) {
    (void)name; (void)cat;
    Env *env = (Env *)e;
    if (!msg) msg = "(null message)";
    if (strcmp(msg, "%s") != 0) {
        for (const char *p = msg; *p; p++) {
            if (*p == '%') {
                if (p[1] == '%') { p++; continue; }
                __atomic_add_fetch(&g_unsafe_format, 1, __ATOMIC_SEQ_CST);
                snprintf(g_unsafe_example, sizeof g_unsafe_example, "%s", msg);
                break;
            }
        }
    }
    if (!env) return;
    va_list ap;
    va_start(ap, msg);
    /* the format is the FMU's; a "%s" one is what issue 3 requires (checked above) */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    vsnprintf(env->last, sizeof env->last, msg, ap);
#pragma GCC diagnostic pop
    va_end(ap);
    env->n_msgs++;
    if (st >= fmi2Error) env->n_errors++;
}

static void *alloc_mem(size_t n, size_t s) { return calloc(n ? n : 1, s ? s : 1); }
static void free_mem(void *p) { free(p); }

/* ---- case bookkeeping ---- */
static char g_detail[1024];
static int g_status; /* 0 pass, 1 fail, 2 skip */
static int g_failures = 0;

static void fail(const char *fmt, ...) __attribute__((format(gnu_printf, 1, 2)));
static void fail(const char *fmt, ...) {
    if (g_status == 1) return;
    g_status = 1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g_detail, sizeof g_detail, fmt, ap);
    va_end(ap);
}
#define CHECK(cond, ...)                \
    do {                                \
        if (!(cond)) {                  \
            fail(__VA_ARGS__);          \
            goto done;                  \
        }                               \
    } while (0)
#define SKIP_IF(cond, why)              \
    do {                                \
        if (cond) {                     \
            g_status = 2;               \
            snprintf(g_detail, sizeof g_detail, "%s", why); \
            goto done;                  \
        }                               \
    } while (0)

static const char *st_name(int s) {
    static const char *n[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
    return (s >= 0 && s <= 5) ? n[s] : "fmi2Status(?)";
}

/* A call that must return `want`; a non-OK `want` must also log a message. */
#define EXPECT(env, call, want)                                                              \
    do {                                                                                     \
        int _before = (env)->n_msgs;                                                         \
        int _s = (int)(call);                                                                \
        CHECK(_s == (want), "%s returned %s, required: %s (last log: '%s')", #call, \
              st_name(_s), st_name(want), (env)->last);                                      \
        CHECK((want) == fmi2OK || (env)->n_msgs > _before, "%s returned %s but logged no message", \
              #call, st_name(_s));                                                           \
    } while (0)

/* ---- helpers ---- */
static fmi2CallbackFunctions callbacks_for(Env *env) {
    fmi2CallbackFunctions cb = {logger, alloc_mem, free_mem, NULL, env};
    return cb;
}

static fmi2Component inst_named(Env *env, fmi2CallbackFunctions *cb, const char *name, int logging) {
    *cb = callbacks_for(env);
    return F.Instantiate(name, fmi2CoSimulation, cfg_guid, cfg_res, cb, 0, logging);
}

/* every instance in the matrix keeps its callbacks alive beside it */
typedef struct { fmi2Component c; fmi2CallbackFunctions cb; Env env; } Inst;

static int make(Inst *I, int logging) {
    memset(I, 0, sizeof *I);
    I->c = inst_named(&I->env, &I->cb, "matrix", logging);
    return I->c != NULL;
}
static int init(Inst *I) {
    return F.SetupExperiment(I->c, 0, 0.0, cfg_start, 0, 0.0) == fmi2OK &&
           F.EnterInitializationMode(I->c) == fmi2OK && F.ExitInitializationMode(I->c) == fmi2OK;
}
static void drop(Inst *I) {
    if (I->c) F.FreeInstance(I->c);
    I->c = NULL;
}
static int read_out(Inst *I, double *out) {
    if (real_out.n == 0) return 1;
    return F.GetReal(I->c, real_out.v, real_out.n, out) == fmi2OK;
}
static int same(const double *a, const double *b, size_t n) { return memcmp(a, b, n * sizeof(double)) == 0; }
/* deterministic input pattern so that the inputs are exercised */
static void set_inputs(fmi2Component c, int k) {
    double u[MAXV];
    for (size_t j = 0; j < real_in.n; j++) u[j] = cfg_amp * sin(0.37 * k + 1.3 * (double)j);
    if (real_in.n) F.SetReal(c, real_in.v, real_in.n, u);
}
static int run_steps(fmi2Component c, double *t, int k0, int n) {
    for (int k = k0; k < k0 + n; k++) {
        set_inputs(c, k);
        if (F.DoStep(c, *t, cfg_h, 1) != fmi2OK) return 0;
        *t = cfg_start + (k + 1) * cfg_h;
    }
    return 1;
}

#define NEED_READY(I)                                                   \
    do {                                                                \
        CHECK(make(&(I), 1), "fmi2Instantiate with valid arguments returned NULL (%s)", (I).env.last); \
        CHECK(init(&(I)), "setup/enter/exit initialization failed (%s)", (I).env.last); \
    } while (0)

/* ===================== the cases ===================== */

/* -- fmi2Instantiate must return NULL on bad arguments (and log where it can) -- */
static void c_inst_wrong_guid(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = F.Instantiate("x", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted a wrong GUID");
    CHECK(env.n_msgs > 0, "wrong GUID rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_null_guid(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = F.Instantiate("x", fmi2CoSimulation, NULL, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted a NULL GUID");
    CHECK(env.n_msgs > 0, "NULL GUID rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_model_exchange(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = NULL;
    SKIP_IF(cfg_me, "the FMU declares ModelExchange");
    c = F.Instantiate("x", fmi2ModelExchange, cfg_guid, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "a Co-Simulation-only FMU accepted fmuType=fmi2ModelExchange");
    CHECK(env.n_msgs > 0, "wrong fmuType rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_invalid_fmutype(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = F.Instantiate("x", (fmi2Type)7, cfg_guid, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted fmuType=7");
    CHECK(env.n_msgs > 0, "invalid fmuType rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_empty_name(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = F.Instantiate("", fmi2CoSimulation, cfg_guid, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted an empty instanceName");
    CHECK(env.n_msgs > 0, "empty instanceName rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_null_name(void) {
    Env env = {0}; fmi2CallbackFunctions cb = callbacks_for(&env);
    fmi2Component c = F.Instantiate(NULL, fmi2CoSimulation, cfg_guid, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted a NULL instanceName");
    CHECK(env.n_msgs > 0, "NULL instanceName rejected without a log message");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_null_callbacks(void) {
    fmi2Component c = F.Instantiate("x", fmi2CoSimulation, cfg_guid, cfg_res, NULL, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted functions=NULL");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_null_logger(void) {
    fmi2CallbackFunctions cb = {NULL, alloc_mem, free_mem, NULL, NULL};
    fmi2Component c = F.Instantiate("x", fmi2CoSimulation, cfg_guid, cfg_res, &cb, 0, 1);
    CHECK(c == NULL, "fmi2Instantiate accepted functions->logger=NULL");
done:
    if (c) F.FreeInstance(c);
}
static void c_inst_two_same_name(void) {
    Inst a = {0}, b = {0};
    memset(&b, 0, sizeof b);
    double oa[MAXV], ob[MAXV], t = cfg_start;
    NEED_READY(a);
    NEED_READY(b);
    CHECK(a.c != b.c, "two instances share one component pointer");
    CHECK(run_steps(a.c, &t, 0, 5), "doStep failed (%s)", a.env.last);
    CHECK(read_out(&a, oa) && read_out(&b, ob), "getReal failed");
    t = cfg_start;
    CHECK(run_steps(b.c, &t, 0, 5), "doStep failed (%s)", b.env.last);
    CHECK(read_out(&b, ob), "getReal failed");
    CHECK(same(oa, ob, real_out.n), "two instances of one name do not evolve identically");
done:
    drop(&a); drop(&b);
}
static void c_free_null(void) { F.FreeInstance(NULL); /* must be harmless */ }
static void c_null_component(void) {
    double r = 0; fmi2FMUstate s = NULL; fmi2ValueReference vr = real_out.n ? real_out.v[0] : 0;
    CHECK(F.DoStep(NULL, 0.0, cfg_h, 1) == fmi2Error, "fmi2DoStep(NULL, ...) did not return fmi2Error");
    CHECK(F.GetReal(NULL, &vr, 1, &r) == fmi2Error, "fmi2GetReal(NULL, ...) did not return fmi2Error");
    CHECK(F.SetReal(NULL, &vr, 1, &r) == fmi2Error, "fmi2SetReal(NULL, ...) did not return fmi2Error");
    CHECK(F.EnterInitializationMode(NULL) == fmi2Error, "fmi2EnterInitializationMode(NULL) did not return fmi2Error");
    CHECK(F.Terminate(NULL) == fmi2Error, "fmi2Terminate(NULL) did not return fmi2Error");
    CHECK(F.Reset(NULL) == fmi2Error, "fmi2Reset(NULL) did not return fmi2Error");
    CHECK(F.SetDebugLogging(NULL, 1, 0, NULL) == fmi2Error, "fmi2SetDebugLogging(NULL, ...) did not return fmi2Error");
    CHECK(F.GetFMUstate(NULL, &s) == fmi2Error, "fmi2GetFMUstate(NULL, ...) did not return fmi2Error");
done:;
}
static void c_version_platform(void) {
    const char *v = F.GetVersion(), *p = F.GetTypesPlatform();
    CHECK(v && strcmp(v, "2.0") == 0, "fmi2GetVersion returned '%s', must be \"2.0\"", v ? v : "(null)");
    CHECK(p && strcmp(p, "default") == 0, "fmi2GetTypesPlatform returned '%s', must be \"default\"", p ? p : "(null)");
done:;
}

/* -- the state machine (FMI 2.0 sec. 4.2.4) -- */
static void c_dostep_before_init(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error);
done: drop(&I);
}
static void c_dostep_in_init_mode(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetupExperiment(I.c, 0, 0.0, cfg_start, 0, 0.0), fmi2OK);
    EXPECT(&I.env, F.EnterInitializationMode(I.c), fmi2OK);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error);
done: drop(&I);
}
static void c_enter_init_twice(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.EnterInitializationMode(I.c), fmi2OK);
    EXPECT(&I.env, F.EnterInitializationMode(I.c), fmi2Error);
done: drop(&I);
}
static void c_exit_init_without_enter(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.ExitInitializationMode(I.c), fmi2Error);
done: drop(&I);
}
static void c_exit_init_twice(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.ExitInitializationMode(I.c), fmi2Error);
done: drop(&I);
}
static void c_setup_after_init(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.SetupExperiment(I.c, 0, 0.0, cfg_start, 0, 0.0), fmi2Error);
done: drop(&I);
}
static void c_getreal_in_instantiated(void) {
    Inst I = {0}; double r;
    SKIP_IF(real_out.n == 0, "no Real output");
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.GetReal(I.c, real_out.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_set_fixed_param_after_init(void) {
    Inst I = {0}; double before = 0, after = 0, v;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_fixed.n == 0, "no fixed Real parameter");
    NEED_READY(I);
    CHECK(F.GetReal(I.c, real_fixed.v, 1, &before) == fmi2OK, "getReal of a fixed parameter failed");
    v = before + 1.0;
    EXPECT(&I.env, F.SetReal(I.c, real_fixed.v, 1, &v), fmi2Error);
    CHECK(F.GetReal(I.c, real_fixed.v, 1, &after) == fmi2OK, "getReal after a rejected setReal failed (%s)", I.env.last);
    CHECK(after == before, "rejected setReal changed the fixed parameter (%g -> %g)", before, after);
done: drop(&I);
}
static void c_set_fixed_param_in_init(void) {
    Inst I = {0}; double v = 0.5, back = 0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_fixed.n == 0, "no fixed Real parameter");
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetupExperiment(I.c, 0, 0.0, cfg_start, 0, 0.0), fmi2OK);
    EXPECT(&I.env, F.EnterInitializationMode(I.c), fmi2OK);
    CHECK(F.GetReal(I.c, real_fixed.v, 1, &v) == fmi2OK, "getReal in initialization mode failed");
    EXPECT(&I.env, F.SetReal(I.c, real_fixed.v, 1, &v), fmi2OK);
    CHECK(F.GetReal(I.c, real_fixed.v, 1, &back) == fmi2OK && back == v, "fixed parameter set in init mode reads back %g, not %g", back, v);
done: drop(&I);
}
static void c_set_tunable_after_init(void) {
    Inst I = {0}; double v, back = 0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_tunable.n == 0, "no tunable Real parameter");
    NEED_READY(I);
    CHECK(F.GetReal(I.c, real_tunable.v, 1, &v) == fmi2OK, "getReal of a tunable parameter failed");
    EXPECT(&I.env, F.SetReal(I.c, real_tunable.v, 1, &v), fmi2OK);
    CHECK(F.GetReal(I.c, real_tunable.v, 1, &back) == fmi2OK && back == v, "tunable parameter reads back %g, not %g", back, v);
done: drop(&I);
}
static void c_set_output_after_init(void) {
    Inst I = {0}; double before = 0, after = 0, v;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0, "no Real output");
    NEED_READY(I);
    CHECK(F.GetReal(I.c, real_out.v, 1, &before) == fmi2OK, "getReal of an output failed");
    v = before + 1.0;
    EXPECT(&I.env, F.SetReal(I.c, real_out.v, 1, &v), fmi2Error);
    CHECK(F.GetReal(I.c, real_out.v, 1, &after) == fmi2OK, "getReal after a rejected setReal failed (%s)", I.env.last);
    CHECK(after == before, "rejected setReal changed the output (%g -> %g)", before, after);
done: drop(&I);
}
static void c_getreal_after_terminate(void) {
    Inst I = {0}; double a[MAXV], b[MAXV], t = cfg_start;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0, "no Real output");
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 3), "doStep failed (%s)", I.env.last);
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.GetReal(I.c, real_out.v, real_out.n, b), fmi2OK); /* allowed in terminated */
    CHECK(same(a, b, real_out.n), "outputs changed by fmi2Terminate");
done: drop(&I);
}
static void c_setreal_after_terminate(void) {
    Inst I = {0}; double v = 0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_in.n == 0, "no Real input");
    NEED_READY(I);
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.SetReal(I.c, real_in.v, 1, &v), fmi2Error);
done: drop(&I);
}
static void c_dostep_after_terminate(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error);
done: drop(&I);
}
static void c_double_terminate(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.Terminate(I.c), fmi2Error);
done: drop(&I);
}
static void c_terminate_in_instantiated(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.Terminate(I.c), fmi2Error);
done: drop(&I);
}
static void c_reset_then_reinit(void) {
    Inst I = {0}; double a0[MAXV], a1[MAXV], b0[MAXV], b1[MAXV], t = cfg_start;
    NEED_READY(I);
    CHECK(read_out(&I, a0), "getReal failed");
    CHECK(run_steps(I.c, &t, 0, 10), "doStep failed (%s)", I.env.last);
    CHECK(read_out(&I, a1), "getReal failed");
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    CHECK(init(&I), "re-initialisation after fmi2Reset failed (%s)", I.env.last);
    CHECK(read_out(&I, b0), "getReal failed");
    CHECK(same(a0, b0, real_out.n), "outputs after reset + init differ from the first initialisation");
    t = cfg_start;
    CHECK(run_steps(I.c, &t, 0, 10), "doStep after reset failed (%s)", I.env.last);
    CHECK(read_out(&I, b1), "getReal failed");
    CHECK(same(a1, b1, real_out.n), "the run after reset differs from the first run");
done: drop(&I);
}
static void c_reset_while_stepping(void) {
    Inst I = {0}; double a0[MAXV], b0[MAXV], t = cfg_start;
    NEED_READY(I);
    CHECK(read_out(&I, a0), "getReal failed");
    CHECK(run_steps(I.c, &t, 0, 4), "doStep failed (%s)", I.env.last);
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    CHECK(init(&I), "re-initialisation after fmi2Reset failed (%s)", I.env.last);
    CHECK(read_out(&I, b0), "getReal failed");
    CHECK(same(a0, b0, real_out.n), "outputs after reset differ from the first initialisation");
done: drop(&I);
}
static void c_reset_in_instantiated(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    CHECK(init(&I), "initialisation after fmi2Reset failed (%s)", I.env.last);
done: drop(&I);
}
static void c_cancel_step_not_pending(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.CancelStep(I.c), fmi2Error); /* only allowed in stepInProgress */
done: drop(&I);
}
static void c_error_state_then_reset(void) {
    Inst I = {0}; double a0[MAXV], b0[MAXV];
    NEED_READY(I);
    CHECK(read_out(&I, a0), "getReal failed");
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, -cfg_h, 1), fmi2Error);
    /* in the error state only get*, reset and free are allowed: doStep must be refused */
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error);
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    CHECK(init(&I), "initialisation after reset from the error state failed (%s)", I.env.last);
    CHECK(read_out(&I, b0), "getReal failed");
    CHECK(same(a0, b0, real_out.n), "outputs after reset from error differ from the first initialisation");
done: drop(&I);
}
static void c_last_successful_time(void) {
    Inst I = {0}; double t = cfg_start, r = -1;
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 7), "doStep failed (%s)", I.env.last);
    EXPECT(&I.env, F.GetRealStatus(I.c, fmi2LastSuccessfulTime, &r), fmi2OK);
    CHECK(fabs(r - t) <= 1e-12 * (1 + fabs(t)), "fmi2LastSuccessfulTime is %.17g, expected %.17g", r, t);
done: drop(&I);
}

/* -- argument checks -- */
static void c_getreal_unknown_vr(void) {
    Inst I = {0}; double r; fmi2ValueReference vr = cfg_unknown;
    NEED_READY(I);
    EXPECT(&I.env, F.GetReal(I.c, &vr, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_setreal_unknown_vr(void) {
    Inst I = {0}; double r = 1.0, a[MAXV], b[MAXV]; fmi2ValueReference vr = cfg_unknown;
    NEED_READY(I);
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.SetReal(I.c, &vr, 1, &r), fmi2Error);
    CHECK(read_out(&I, b), "getReal after a rejected setReal failed (%s)", I.env.last);
    CHECK(same(a, b, real_out.n), "a rejected setReal changed the outputs");
done: drop(&I);
}
static void c_getinteger_unknown_vr(void) {
    Inst I = {0}; int r; fmi2ValueReference vr = cfg_unknown;
    NEED_READY(I);
    EXPECT(&I.env, F.GetInteger(I.c, &vr, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_getreal_on_integer_vr(void) {
    Inst I = {0}; double r;
    memset(&I, 0, sizeof I);
    SKIP_IF(int_only.n == 0, "no Integer value reference that is not also a Real one");
    NEED_READY(I);
    EXPECT(&I.env, F.GetReal(I.c, int_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_getinteger_on_real_vr(void) {
    Inst I = {0}; int r;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_only.n == 0, "no Real value reference that is not also an Integer one");
    NEED_READY(I);
    EXPECT(&I.env, F.GetInteger(I.c, real_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_getboolean_on_real_vr(void) {
    Inst I = {0}; int r;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_only.n == 0, "no Real-only value reference");
    NEED_READY(I);
    EXPECT(&I.env, F.GetBoolean(I.c, real_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_getstring_on_real_vr(void) {
    Inst I = {0}; fmi2String r = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_only.n == 0, "no Real-only value reference");
    NEED_READY(I);
    EXPECT(&I.env, F.GetString(I.c, real_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_setinteger_on_real_vr(void) {
    Inst I = {0}; int r = 1;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_only.n == 0, "no Real-only value reference");
    NEED_READY(I);
    EXPECT(&I.env, F.SetInteger(I.c, real_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_setreal_on_bool_vr(void) {
    Inst I = {0}; double r = 1;
    memset(&I, 0, sizeof I);
    SKIP_IF(bool_only.n == 0, "no Boolean-only value reference");
    NEED_READY(I);
    EXPECT(&I.env, F.SetReal(I.c, bool_only.v, 1, &r), fmi2Error);
done: drop(&I);
}
static void c_nvr0_null_arrays(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.GetReal(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.GetInteger(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.GetBoolean(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.GetString(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.SetReal(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.SetInteger(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.SetBoolean(I.c, NULL, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.SetString(I.c, NULL, 0, NULL), fmi2OK);
done: drop(&I);
}
static void c_null_vr_array(void) {
    Inst I = {0}; double r[4];
    NEED_READY(I);
    EXPECT(&I.env, F.GetReal(I.c, NULL, 1, r), fmi2Error);
done: drop(&I);
}
static void c_null_value_array_get(void) {
    Inst I = {0};
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0, "no Real output");
    NEED_READY(I);
    EXPECT(&I.env, F.GetReal(I.c, real_out.v, 1, NULL), fmi2Error);
done: drop(&I);
}
static void c_null_value_array_set(void) {
    Inst I = {0};
    memset(&I, 0, sizeof I);
    SKIP_IF(real_in.n == 0, "no Real input");
    NEED_READY(I);
    EXPECT(&I.env, F.SetReal(I.c, real_in.v, 1, NULL), fmi2Error);
done: drop(&I);
}
static void setreal_nonfinite(double bad) {
    Inst I = {0}; double good = 0.25, back = 0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_in.n == 0, "no Real input");
    NEED_READY(I);
    EXPECT(&I.env, F.SetReal(I.c, real_in.v, 1, &good), fmi2OK);
    EXPECT(&I.env, F.SetReal(I.c, real_in.v, 1, &bad), fmi2Error);
    CHECK(F.GetReal(I.c, real_in.v, 1, &back) == fmi2OK, "getReal after a rejected setReal failed (%s)", I.env.last);
    CHECK(back == good, "a rejected non-finite setReal left the input at %g instead of the previous %g", back, good);
done: drop(&I);
}
static void c_setreal_nan(void) { setreal_nonfinite(NAN); }
static void c_setreal_inf(void) { setreal_nonfinite(INFINITY); }
static void c_setreal_neg_inf(void) { setreal_nonfinite(-INFINITY); }
static void c_setstring_null(void) {
    Inst I = {0}; fmi2String s = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(str_in.n == 0, "no settable String");
    NEED_READY(I);
    EXPECT(&I.env, F.SetString(I.c, str_in.v, 1, &s), fmi2Error);
done: drop(&I);
}
static void c_set_get_roundtrip(void) {
    Inst I = {0}; double r = 0.125, rb = 0; int i = 2, ib = 0, b = 1, bb = 0; fmi2String s = "hydroarm", sb = NULL;
    NEED_READY(I);
    if (real_in.n) {
        EXPECT(&I.env, F.SetReal(I.c, real_in.v, 1, &r), fmi2OK);
        EXPECT(&I.env, F.GetReal(I.c, real_in.v, 1, &rb), fmi2OK);
        CHECK(rb == r, "Real input reads back %g, not %g", rb, r);
    }
    if (int_in.n) {
        EXPECT(&I.env, F.GetInteger(I.c, int_in.v, 1, &i), fmi2OK); /* a valid (enumeration) value */
        EXPECT(&I.env, F.SetInteger(I.c, int_in.v, 1, &i), fmi2OK);
        EXPECT(&I.env, F.GetInteger(I.c, int_in.v, 1, &ib), fmi2OK);
        CHECK(ib == i, "Integer reads back %d, not %d", ib, i);
    }
    if (bool_in.n) {
        EXPECT(&I.env, F.SetBoolean(I.c, bool_in.v, 1, &b), fmi2OK);
        EXPECT(&I.env, F.GetBoolean(I.c, bool_in.v, 1, &bb), fmi2OK);
        CHECK(bb == b, "Boolean reads back %d, not %d", bb, b);
    }
    if (str_in.n) {
        EXPECT(&I.env, F.SetString(I.c, str_in.v, 1, &s), fmi2OK);
        EXPECT(&I.env, F.GetString(I.c, str_in.v, 1, &sb), fmi2OK);
        CHECK(sb && strcmp(sb, s) == 0, "String reads back '%s', not '%s'", sb ? sb : "(null)", s);
    }
done: drop(&I);
}
static void c_dostep_negative_h(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, -cfg_h, 1), fmi2Error);
done: drop(&I);
}
static void c_dostep_zero_h(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, 0.0, 1), fmi2Error);
done: drop(&I);
}
static void c_dostep_nan_h(void) {
    Inst I = {0};
    NEED_READY(I);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, NAN, 1), fmi2Error);
done: drop(&I);
}
/* issue 20: a step a host's typo makes huge, or an input 1e12: the call returns (the watchdog
 * catches a hang), and a step that answers fmi2OK or fmi2Warning leaves finite outputs. */
static int all_finite_out(Inst *I) {
    double a[MAXV];
    if (!read_out(I, a)) return 0;
    for (size_t j = 0; j < real_out.n; j++)
        if (!isfinite(a[j])) return 0;
    return 1;
}
static void c_dostep_huge_h(void) {
    Inst I = {0}; int s;
    NEED_READY(I);
    s = (int)F.DoStep(I.c, cfg_start, 1e300, 1);
    CHECK(s != fmi2Fatal && s != fmi2Pending, "doStep(1e300) returned %s", st_name(s));
    if (s == fmi2OK || s == fmi2Warning) CHECK(all_finite_out(&I), "doStep(1e300) answered %s with a non-finite output", st_name(s));
done: drop(&I);
}
static void c_dostep_huge_input(void) {
    Inst I = {0}; double u[MAXV]; int s;
    SKIP_IF(real_in.n == 0, "no Real input");
    NEED_READY(I);
    for (size_t j = 0; j < real_in.n; j++) u[j] = 1e12;
    EXPECT(&I.env, F.SetReal(I.c, real_in.v, real_in.n, u), fmi2OK);
    s = (int)F.DoStep(I.c, cfg_start, cfg_h, 1);
    CHECK(s != fmi2Fatal && s != fmi2Pending, "doStep with inputs 1e12 returned %s", st_name(s));
    if (s == fmi2OK || s == fmi2Warning) CHECK(all_finite_out(&I), "doStep with inputs 1e12 answered %s with a non-finite output", st_name(s));
done: drop(&I);
}
static void c_dostep_wrong_point(void) {
    Inst I = {0}; double a[MAXV], b[MAXV];
    NEED_READY(I);
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.DoStep(I.c, cfg_start + 0.5, cfg_h, 1), fmi2Error);
    CHECK(read_out(&I, b), "getReal after a rejected doStep failed (%s)", I.env.last);
    CHECK(same(a, b, real_out.n), "a rejected doStep changed the outputs");
done: drop(&I);
}
static void c_dostep_inexact_point(void) {
    Inst I = {0}; double t = cfg_start;
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 10), "doStep failed (%s)", I.env.last);
    /* an importer accumulating t += h is off by a few ulps: must be accepted */
    EXPECT(&I.env, F.DoStep(I.c, t * (1 + 4e-16) + 1e-17, cfg_h, 1), fmi2OK);
done: drop(&I);
}
static void c_dostep_past_stop(void) {
    Inst I = {0}; double stop = cfg_start + 2 * cfg_h;
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetupExperiment(I.c, 0, 0.0, cfg_start, 1, stop), fmi2OK);
    EXPECT(&I.env, F.EnterInitializationMode(I.c), fmi2OK);
    EXPECT(&I.env, F.ExitInitializationMode(I.c), fmi2OK);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2OK);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start + cfg_h, cfg_h, 1), fmi2OK); /* ends at stopTime: OK */
    EXPECT(&I.env, F.DoStep(I.c, stop, cfg_h, 1), fmi2Error);          /* past stopTime (sec. 2.1.6) */
done: drop(&I);
}
static void c_debug_logging_known(void) {
    Inst I = {0};
    memset(&I, 0, sizeof I);
    SKIP_IF(cfg_ncat == 0, "no LogCategories declared");
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetDebugLogging(I.c, 1, cfg_ncat, cfg_categories), fmi2OK);
    EXPECT(&I.env, F.SetDebugLogging(I.c, 0, 0, NULL), fmi2OK);
    EXPECT(&I.env, F.SetDebugLogging(I.c, 1, 0, NULL), fmi2OK);
done: drop(&I);
}
static void c_debug_logging_unknown(void) {
    Inst I = {0}; fmi2String cat[1] = {"noSuchCategory"};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetDebugLogging(I.c, 1, 1, cat), fmi2Error);
done: drop(&I);
}
static void c_debug_logging_null_categories(void) {
    Inst I = {0};
    CHECK(make(&I, 1), "instantiate failed");
    EXPECT(&I.env, F.SetDebugLogging(I.c, 1, 2, NULL), fmi2Error);
done: drop(&I);
}
static void c_error_logged_logging_off(void) {
    Inst I = {0};
    CHECK(make(&I, 0), "instantiate with loggingOn=false failed");
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error); /* logged although logging is off */
done: drop(&I);
}
static void c_log_format_safe(void) {
    /* an instance name with conversions: must reach the logger as data, never as format */
    Env env = {0}; fmi2CallbackFunctions cb;
    fmi2Component c = inst_named(&env, &cb, "%s%n%s%d", 1);
    CHECK(c != NULL, "instantiate failed with a '%%'-containing name");
    CHECK(F.DoStep(c, cfg_start, cfg_h, 1) == fmi2Error, "doStep before init accepted");
    CHECK(env.n_msgs > 0, "no message logged");
    {
        double r = 0; fmi2ValueReference vr = cfg_unknown; fmi2String cat[1] = {"%s%n"};
        F.SetDebugLogging(c, 1, 1, cat);
        F.GetReal(c, &vr, 1, &r);
        F.EnterInitializationMode(c);
        F.EnterInitializationMode(c);
    }
    CHECK(g_unsafe_format == 0, "%d message(s) passed as a format string, e.g. '%s' (issue 3: pass \"%%s\", msg)",
          g_unsafe_format, g_unsafe_example);
done:
    if (c) F.FreeInstance(c);
}

/* -- FMU state (sec. 2.1.8) -- */
static void c_fmustate_roundtrip(void) {
    Inst I = {0}; double t = cfg_start, t0, a[MAXV], b[MAXV]; fmi2FMUstate s = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_state, "canGetAndSetFMUstate is false");
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 5), "doStep failed (%s)", I.env.last);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    CHECK(s != NULL, "fmi2GetFMUstate returned OK but a NULL state");
    t0 = t;
    CHECK(run_steps(I.c, &t, 5, 10), "doStep failed (%s)", I.env.last);
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.SetFMUstate(I.c, s), fmi2OK);
    t = t0;
    CHECK(run_steps(I.c, &t, 5, 10), "doStep after fmi2SetFMUstate failed (%s)", I.env.last);
    CHECK(read_out(&I, b), "getReal failed");
    CHECK(same(a, b, real_out.n), "replay after fmi2SetFMUstate is not bit-identical");
    /* overwrite an existing state in place (sec. 2.1.8: *FMUstate != NULL) */
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    EXPECT(&I.env, F.FreeFMUstate(I.c, &s), fmi2OK);
    CHECK(s == NULL, "fmi2FreeFMUstate did not set *FMUstate to NULL");
done:
    if (s && I.c) F.FreeFMUstate(I.c, &s);
    drop(&I);
}
static void c_fmustate_serialize_roundtrip(void) {
    Inst I = {0}, J = {0}; double t = cfg_start, t0, a[MAXV], b[MAXV]; fmi2FMUstate s = NULL, d = NULL;
    size_t n = 0; fmi2Byte *buf = NULL;
    memset(&I, 0, sizeof I); memset(&J, 0, sizeof J);
    SKIP_IF(!cfg_can_serialize, "canSerializeFMUstate is false");
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 5), "doStep failed (%s)", I.env.last);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    EXPECT(&I.env, F.SerializedFMUstateSize(I.c, s, &n), fmi2OK);
    CHECK(n > 0 && n < (1u << 30), "implausible serialized size %zu", n);
    buf = malloc(n);
    EXPECT(&I.env, F.SerializeFMUstate(I.c, s, buf, n), fmi2OK);
    t0 = t;
    CHECK(run_steps(I.c, &t, 5, 10), "doStep failed (%s)", I.env.last);
    CHECK(read_out(&I, a), "getReal failed");
    /* restore into a second, fresh instance */
    NEED_READY(J);
    EXPECT(&J.env, F.DeSerializeFMUstate(J.c, buf, n, &d), fmi2OK);
    EXPECT(&J.env, F.SetFMUstate(J.c, d), fmi2OK);
    t = t0;
    CHECK(run_steps(J.c, &t, 5, 10), "doStep after deserialize failed (%s)", J.env.last);
    CHECK(read_out(&J, b), "getReal failed");
    CHECK(same(a, b, real_out.n), "a deserialized state does not replay bit-identically");
done:
    free(buf);
    if (s && I.c) F.FreeFMUstate(I.c, &s);
    if (d && J.c) F.FreeFMUstate(J.c, &d);
    drop(&I); drop(&J);
}
static void c_fmustate_corrupted(void) {
    Inst I = {0}; double t = cfg_start, a[MAXV], b[MAXV]; fmi2FMUstate s = NULL, d = NULL;
    size_t n = 0; fmi2Byte *buf = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_serialize, "canSerializeFMUstate is false");
    NEED_READY(I);
    CHECK(run_steps(I.c, &t, 0, 5), "doStep failed (%s)", I.env.last);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    EXPECT(&I.env, F.SerializedFMUstateSize(I.c, s, &n), fmi2OK);
    CHECK(n >= 2, "serialized size %zu", n);
    buf = malloc(n);
    EXPECT(&I.env, F.SerializeFMUstate(I.c, s, buf, n), fmi2OK);
    CHECK(read_out(&I, a), "getReal failed");
    /* truncated */
    EXPECT(&I.env, F.DeSerializeFMUstate(I.c, buf, n - 1, &d), fmi2Error);
    if (d) F.FreeFMUstate(I.c, &d);
    CHECK(read_out(&I, b), "getReal after a rejected deserialize failed (%s)", I.env.last);
    CHECK(same(a, b, real_out.n), "a rejected deserialize changed the instance");
done:
    free(buf);
    if (s && I.c) F.FreeFMUstate(I.c, &s);
    drop(&I);
}
static void c_fmustate_garbage(void) {
    Inst I = {0}; double a[MAXV], b[MAXV]; fmi2FMUstate d = NULL;
    fmi2Byte junk[64];
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_serialize, "canSerializeFMUstate is false");
    for (size_t k = 0; k < sizeof junk; k++) junk[k] = (fmi2Byte)(0xA5 ^ (k * 37));
    NEED_READY(I);
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.DeSerializeFMUstate(I.c, junk, sizeof junk, &d), fmi2Error);
    if (d) F.FreeFMUstate(I.c, &d);
    CHECK(read_out(&I, b), "getReal after a rejected deserialize failed (%s)", I.env.last);
    CHECK(same(a, b, real_out.n), "a rejected deserialize changed the instance");
done: drop(&I);
}
/* A genuine serialized state whose machine state is set to Fatal (6 in hydroarm's format:
 * "HYDROFMU", u32 version, u64 GUID length, GUID, u8 state): no FMU state is ever taken in
 * Fatal, so it must be refused. Accepted, it put the instance into Fatal, which refuses
 * fmi2FreeFMUstate, and the host's FMU states leaked (found by fuzz_controller). */
static void c_fmustate_fatal_state(void) {
    Inst I = {0}; double a[MAXV], b[MAXV]; fmi2FMUstate s = NULL, d = NULL;
    size_t n = 0, at = 0; fmi2Byte *buf = NULL; uint64_t glen = 0;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_serialize, "canSerializeFMUstate is false");
    NEED_READY(I);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    EXPECT(&I.env, F.SerializedFMUstateSize(I.c, s, &n), fmi2OK);
    buf = malloc(n);
    EXPECT(&I.env, F.SerializeFMUstate(I.c, s, buf, n), fmi2OK);
    SKIP_IF(n < 21 || memcmp(buf, "HYDROFMU", 8) != 0, "not a hydroarm serialized state");
    for (int k = 7; k >= 0; k--) glen = glen << 8 | (unsigned char)buf[12 + k];
    at = 20 + (size_t)glen;
    CHECK(glen < n && at < n, "GUID length %llu of a %zu-byte state", (unsigned long long)glen, n);
    buf[at] = 6;
    CHECK(read_out(&I, a), "getReal failed");
    EXPECT(&I.env, F.DeSerializeFMUstate(I.c, buf, n, &d), fmi2Error);
    if (d) {
        F.SetFMUstate(I.c, d);
        EXPECT(&I.env, F.FreeFMUstate(I.c, &d), fmi2OK);
    }
    CHECK(read_out(&I, b), "getReal after a rejected deserialize failed (%s)", I.env.last);
    CHECK(same(a, b, real_out.n), "a rejected deserialize changed the instance");
    EXPECT(&I.env, F.FreeFMUstate(I.c, &s), fmi2OK);
done:
    free(buf);
    if (s && I.c) F.FreeFMUstate(I.c, &s);
    drop(&I);
}
static void c_serialize_small_buffer(void) {
    Inst I = {0}; fmi2FMUstate s = NULL; size_t n = 0; fmi2Byte *buf = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_serialize, "canSerializeFMUstate is false");
    NEED_READY(I);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    EXPECT(&I.env, F.SerializedFMUstateSize(I.c, s, &n), fmi2OK);
    CHECK(n >= 2, "serialized size %zu", n);
    buf = malloc(n);
    EXPECT(&I.env, F.SerializeFMUstate(I.c, s, buf, n - 1), fmi2Error);
done:
    free(buf);
    if (s && I.c) F.FreeFMUstate(I.c, &s);
    drop(&I);
}
static void c_free_null_fmustate(void) {
    Inst I = {0}; fmi2FMUstate s = NULL;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_state, "canGetAndSetFMUstate is false");
    NEED_READY(I);
    EXPECT(&I.env, F.FreeFMUstate(I.c, &s), fmi2OK); /* a NULL state: the call is ignored */
done: drop(&I);
}
static void c_set_null_fmustate(void) {
    Inst I = {0};
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_can_state, "canGetAndSetFMUstate is false");
    NEED_READY(I);
    EXPECT(&I.env, F.SetFMUstate(I.c, NULL), fmi2Error);
done: drop(&I);
}

/* ===================== Model Exchange (FMI 2.0 sec. 3.2.3) ===================== */
#define MAXX 256
static int make_me(Inst *I) {
    memset(I, 0, sizeof *I);
    I->cb = callbacks_for(&I->env);
    I->c = F.Instantiate("me", fmi2ModelExchange, cfg_guid, cfg_res, &I->cb, 0, 1);
    return I->c != NULL;
}
/* An ME instance initialised, through the initial event, in ContinuousTimeMode (ct) or EventMode. */
static int me_ready(Inst *I, int ct) {
    fmi2EventInfo e;
    if (!make_me(I) || F.SetupExperiment(I->c, 0, 0.0, cfg_start, 0, 0.0) != fmi2OK ||
        F.EnterInitializationMode(I->c) != fmi2OK || F.ExitInitializationMode(I->c) != fmi2OK)
        return 0;
    if (F.NewDiscreteStates(I->c, &e) != fmi2OK || e.newDiscreteStatesNeeded) return 0;
    return !ct || F.EnterContinuousTimeMode(I->c) == fmi2OK;
}
/* The same instance again after an error: fmi2Reset and initialised anew (cheaper than a new
 * instance, whose fmi2Instantiate builds the variable table and the GUID). */
static int me_again(Inst *I, int ct) {
    fmi2EventInfo e;
    if (F.Reset(I->c) != fmi2OK || F.SetupExperiment(I->c, 0, 0.0, cfg_start, 0, 0.0) != fmi2OK ||
        F.EnterInitializationMode(I->c) != fmi2OK || F.ExitInitializationMode(I->c) != fmi2OK)
        return 0;
    if (F.NewDiscreteStates(I->c, &e) != fmi2OK || e.newDiscreteStatesNeeded) return 0;
    return !ct || F.EnterContinuousTimeMode(I->c) == fmi2OK;
}
#define AGAIN_ME(I, ct) CHECK(me_again(&(I), ct), "reset and re-initialisation failed (%s)", (I).env.last)
#define NEED_ME(I, ct)                                                                  \
    do {                                                                                \
        SKIP_IF(!cfg_me, "the FMU is Co-Simulation only");                              \
        CHECK(cfg_nx > 0 && cfg_nx <= MAXX - 1 && cfg_ni >= 0 && cfg_ni <= MAXX - 1, "nx %d / ni %d out of range", cfg_nx, cfg_ni); \
        CHECK(me_ready(&(I), ct), "ME instantiate/initialise failed (%s)", (I).env.last); \
    } while (0)

/* The whole life of an ME instance: states, derivatives, nominals, indicators, a completed
 * step, an event, termination; every value finite. */
static void c_me_lifecycle(void) {
    Inst I = {0}; double x[MAXX], dx[MAXX], nom[MAXX], z[MAXX], y[MAXV]; fmi2Boolean ev = 1, term = 1;
    NEED_ME(I, 1);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK);
    EXPECT(&I.env, F.GetNominalsOfContinuousStates(I.c, nom, (size_t)cfg_nx), fmi2OK);
    for (int k = 0; k < 10; k++) {
        double t = cfg_start + (k + 1) * cfg_h;
        set_inputs(I.c, k);
        EXPECT(&I.env, F.SetTime(I.c, t), fmi2OK);
        EXPECT(&I.env, F.GetDerivatives(I.c, dx, (size_t)cfg_nx), fmi2OK);
        for (int i = 0; i < cfg_nx; i++) x[i] += cfg_h * dx[i]; /* explicit Euler */
        EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK);
        EXPECT(&I.env, F.CompletedIntegratorStep(I.c, 1, &ev, &term), fmi2OK);
        CHECK(!ev && !term, "CompletedIntegratorStep asked for an event (%d) or the end (%d)", ev, term);
    }
    EXPECT(&I.env, F.GetEventIndicators(I.c, z, (size_t)cfg_ni), fmi2OK);
    for (int i = 0; i < cfg_nx; i++) {
        CHECK(isfinite(dx[i]) && isfinite(x[i]), "state %d or its derivative not finite", i);
        CHECK(nom[i] > 0 && isfinite(nom[i]), "nominal %d = %g", i, nom[i]);
    }
    CHECK(read_out(&I, y), "fmi2GetReal of the outputs in ContinuousTimeMode failed (%s)", I.env.last);
    EXPECT(&I.env, F.EnterEventMode(I.c), fmi2OK);
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.GetDerivatives(I.c, dx, (size_t)cfg_nx), fmi2OK);
done: drop(&I);
}

/* ME calls outside their states (an error leaves the instance in Error: reset after each). */
static void c_me_calls_out_of_state(void) {
    Inst I = {0}; double x[MAXX]; fmi2EventInfo e; fmi2Boolean ev, term;
    SKIP_IF(!cfg_me, "the FMU is Co-Simulation only");
    CHECK(make_me(&I), "ME instantiate failed (%s)", I.env.last);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start), fmi2Error); /* Instantiated */
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    EXPECT(&I.env, F.GetDerivatives(I.c, x, (size_t)cfg_nx), fmi2Error); /* Instantiated */
    AGAIN_ME(I, 0); /* EventMode */
    EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2Error);
    AGAIN_ME(I, 0);
    EXPECT(&I.env, F.CompletedIntegratorStep(I.c, 1, &ev, &term), fmi2Error);
    AGAIN_ME(I, 1); /* ContinuousTimeMode */
    EXPECT(&I.env, F.NewDiscreteStates(I.c, &e), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.EnterContinuousTimeMode(I.c), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.ExitInitializationMode(I.c), fmi2Error);
    AGAIN_ME(I, 1);
    if (bool_in.n) { /* only continuous Reals may be set in ContinuousTimeMode */
        fmi2Boolean b = 1;
        EXPECT(&I.env, F.SetBoolean(I.c, bool_in.v, 1, &b), fmi2Error);
    }
done: drop(&I);
}

/* NULL arrays with nx > 0 and NULL out-pointers are errors; nx/ni = 0 with NULL is not a call
 * of this FMU's sizes (an error too unless ni is 0). */
static void c_me_null_arrays(void) {
    Inst I = {0}; fmi2Boolean b;
    NEED_ME(I, 1);
    EXPECT(&I.env, F.SetContinuousStates(I.c, NULL, (size_t)cfg_nx), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetDerivatives(I.c, NULL, (size_t)cfg_nx), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetContinuousStates(I.c, NULL, (size_t)cfg_nx), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetNominalsOfContinuousStates(I.c, NULL, (size_t)cfg_nx), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.CompletedIntegratorStep(I.c, 1, NULL, &b), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetEventIndicators(I.c, NULL, (size_t)cfg_ni), cfg_ni == 0 ? fmi2OK : fmi2Error);
    AGAIN_ME(I, 0);
    EXPECT(&I.env, F.NewDiscreteStates(I.c, NULL), fmi2Error);
done: drop(&I);
}

/* nx and ni other than the FMU's are errors with a message; the instance recovers by reset. */
static void c_me_wrong_nx_ni(void) {
    Inst I = {0}; double x[MAXX] = {0};
    NEED_ME(I, 1);
    EXPECT(&I.env, F.GetDerivatives(I.c, x, (size_t)cfg_nx + 1), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x, (size_t)cfg_nx - 1), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetEventIndicators(I.c, x, (size_t)cfg_ni + 1), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetNominalsOfContinuousStates(I.c, x, (size_t)cfg_nx + 1), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK);
    EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx - 1), fmi2Error);
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    CHECK(F.SetupExperiment(I.c, 0, 0.0, cfg_start, 0, 0.0) == fmi2OK && F.EnterInitializationMode(I.c) == fmi2OK &&
          F.ExitInitializationMode(I.c) == fmi2OK, "re-initialisation after reset failed (%s)", I.env.last);
done: drop(&I);
}

/* A NaN or infinite state is refused, and the states stay as they were. */
static void c_me_nan_state(void) {
    Inst I = {0}; double x[MAXX], x0[MAXX];
    NEED_ME(I, 1);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x0, (size_t)cfg_nx), fmi2OK);
    memcpy(x, x0, sizeof x);
    x[cfg_nx - 1] = NAN;
    EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2Error);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK); /* allowed in Error */
    CHECK(same(x, x0, (size_t)cfg_nx), "a refused NaN state changed the states");
    AGAIN_ME(I, 1);
    memcpy(x, x0, sizeof x);
    x[0] = -INFINITY;
    EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2Error);
done: drop(&I);
}

/* fmi2SetTime: NaN, and back before the last completed integrator step, are errors; back
 * within a step not yet completed is not. */
static void c_me_settime_backwards(void) {
    Inst I = {0}; fmi2Boolean ev, term;
    NEED_ME(I, 1);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start + 2 * cfg_h), fmi2OK);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start + cfg_h), fmi2OK);
    EXPECT(&I.env, F.CompletedIntegratorStep(I.c, 1, &ev, &term), fmi2OK);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start + 0.5 * cfg_h), fmi2Error);
    AGAIN_ME(I, 1);
    EXPECT(&I.env, F.SetTime(I.c, NAN), fmi2Error);
done: drop(&I);
}

/* Co-Simulation calls on an ME instance and ME calls on a CS instance: errors naming the
 * interface, in every state where the call would otherwise be allowed. */
static void c_me_cs_calls_on_me(void) {
    Inst I = {0}; double r;
    NEED_ME(I, 1);
    EXPECT(&I.env, F.DoStep(I.c, cfg_start, cfg_h, 1), fmi2Error);
    CHECK(strstr(I.env.last, "Co-Simulation") != NULL, "message does not name the interface: '%s'", I.env.last);
    AGAIN_ME(I, 1);
    CHECK(F.Terminate(I.c) == fmi2OK, "terminate failed");
    EXPECT(&I.env, F.GetRealStatus(I.c, fmi2LastSuccessfulTime, &r), fmi2Error);
done: drop(&I);
}
static void c_me_calls_on_cs(void) {
    Inst I = {0}; double x[MAXX]; fmi2Boolean ev, term;
    SKIP_IF(!cfg_me, "the FMU is Co-Simulation only");
    NEED_READY(I);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start), fmi2Error);
    CHECK(strstr(I.env.last, "Model Exchange") != NULL, "message does not name the interface: '%s'", I.env.last);
#define AGAIN_CS() CHECK(F.Reset(I.c) == fmi2OK && init(&I), "reset and re-initialisation failed (%s)", I.env.last)
    AGAIN_CS();
    EXPECT(&I.env, F.GetDerivatives(I.c, x, (size_t)cfg_nx), fmi2Error);
    AGAIN_CS();
    EXPECT(&I.env, F.EnterEventMode(I.c), fmi2Error);
    AGAIN_CS();
    EXPECT(&I.env, F.CompletedIntegratorStep(I.c, 1, &ev, &term), fmi2Error);
#undef AGAIN_CS
    EXPECT(&I.env, F.Reset(I.c), fmi2OK);
    EXPECT(&I.env, F.GetNominalsOfContinuousStates(I.c, x, (size_t)cfg_nx), fmi2Error); /* Instantiated */
done: drop(&I);
}

/* The FMU state of an ME instance: saved, states changed, restored (bit for bit), serialized
 * and read back; a CS instance's serialized state is refused by an ME instance. */
static void c_me_fmustate(void) {
    Inst I = {0}, J = {0}; double x0[MAXX], x[MAXX]; fmi2FMUstate s = NULL, s2 = NULL, s3 = NULL;
    char *buf = NULL, *cbuf = NULL; size_t n = 0, cn = 0;
    SKIP_IF(!cfg_can_state || !cfg_can_serialize, "no FMU state");
    NEED_ME(I, 1);
    EXPECT(&I.env, F.SetTime(I.c, cfg_start + cfg_h), fmi2OK);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x0, (size_t)cfg_nx), fmi2OK);
    EXPECT(&I.env, F.GetFMUstate(I.c, &s), fmi2OK);
    for (int i = 0; i < cfg_nx; i++) x[i] = x0[i] + 0.01;
    EXPECT(&I.env, F.SetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK);
    EXPECT(&I.env, F.SetFMUstate(I.c, s), fmi2OK);
    EXPECT(&I.env, F.GetContinuousStates(I.c, x, (size_t)cfg_nx), fmi2OK);
    CHECK(same(x, x0, (size_t)cfg_nx), "SetFMUstate did not restore the states");
    EXPECT(&I.env, F.SerializedFMUstateSize(I.c, s, &n), fmi2OK);
    buf = malloc(n);
    EXPECT(&I.env, F.SerializeFMUstate(I.c, s, buf, n), fmi2OK);
    EXPECT(&I.env, F.DeSerializeFMUstate(I.c, buf, n, &s2), fmi2OK);
    EXPECT(&I.env, F.SetFMUstate(I.c, s2), fmi2OK);
    EXPECT(&I.env, F.SetContinuousStates(I.c, x0, (size_t)cfg_nx), fmi2OK); /* still ContinuousTimeMode */
    NEED_READY(J);
    EXPECT(&J.env, F.GetFMUstate(J.c, &s3), fmi2OK);
    EXPECT(&J.env, F.SerializedFMUstateSize(J.c, s3, &cn), fmi2OK);
    cbuf = malloc(cn);
    EXPECT(&J.env, F.SerializeFMUstate(J.c, s3, cbuf, cn), fmi2OK);
    F.FreeFMUstate(I.c, &s2);
    EXPECT(&I.env, F.DeSerializeFMUstate(I.c, cbuf, cn, &s2), fmi2Error); /* a StepComplete state */
done:
    if (I.c && s) F.FreeFMUstate(I.c, &s);
    if (I.c && s2) F.FreeFMUstate(I.c, &s2);
    if (J.c && s3) F.FreeFMUstate(J.c, &s3);
    free(buf); free(cbuf);
    drop(&I); drop(&J);
}

/* -- the derivative calls: refused with a message where the capability is not declared;
 *    where it is, a valid call is fmi2OK and NULL arrays, unknown value references, wrong
 *    orders and calls out of state are fmi2Error with a message -- */
static void c_dirder_checked(void) {
    Inst I = {0};
    fmi2Real seed = 1.0, out = 0.0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0 || real_in.n == 0, "no Real output or input");
    NEED_READY(I);
    if (!cfg_dd) {
        EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, real_in.v, 1, &seed, &out), fmi2Error);
        goto done;
    }
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, real_in.v, 1, &seed, &out), fmi2OK);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, NULL, 0, NULL, 0, NULL, NULL), fmi2OK);
done: drop(&I);
}
static void c_dirder_null_arrays(void) {
    Inst I = {0};
    fmi2ValueReference bad = cfg_unknown;
    fmi2Real seed = 1.0, out = 0.0;
    memset(&I, 0, sizeof I);
    SKIP_IF(!cfg_dd, "providesDirectionalDerivative is false");
    SKIP_IF(real_out.n == 0 || real_in.n == 0, "no Real output or input");
    NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, NULL, 1, real_in.v, 1, &seed, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, NULL, 1, &seed, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, real_in.v, 1, NULL, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, real_in.v, 1, &seed, NULL), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, &bad, 1, real_in.v, 1, &seed, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, &bad, 1, &seed, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    /* an input is no unknown, an output no known */
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_in.v, 1, real_out.v, 1, &seed, &out), fmi2Error);
done: drop(&I);
}
static void c_dirder_wrong_state(void) {
    Inst I = {0};
    fmi2Real seed = 1.0, out = 0.0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0 || real_in.n == 0, "no Real output or input");
    CHECK(make(&I, 1), "fmi2Instantiate returned NULL");
    EXPECT(&I.env, F.GetDirectionalDerivative(I.c, real_out.v, 1, real_in.v, 1, &seed, &out), fmi2Error);
done: drop(&I);
}
static void c_output_derivatives_checked(void) {
    Inst I = {0};
    fmi2Integer one = 1, over = cfg_out_order + 1;
    fmi2ValueReference bad = cfg_unknown;
    fmi2Real out = 0.0;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_out.n == 0, "no Real output");
    NEED_READY(I);
    if (cfg_out_order == 0) {
        EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, &one, &out), fmi2Error);
        goto done;
    }
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, &one, &out), fmi2OK);
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, &over, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, NULL, &out), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, &one, NULL), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, &bad, 1, &one, &out), fmi2Error);
    drop(&I);
    CHECK(make(&I, 1), "fmi2Instantiate returned NULL");
    EXPECT(&I.env, F.GetRealOutputDerivatives(I.c, real_out.v, 1, &one, &out), fmi2Error); /* Instantiated */
done: drop(&I);
}
static void c_input_derivatives_checked(void) {
    Inst I = {0};
    fmi2Integer one = 1, two = 2;
    fmi2ValueReference bad = cfg_unknown;
    fmi2Real d = 0.5, t = cfg_start;
    memset(&I, 0, sizeof I);
    SKIP_IF(real_in.n == 0, "no Real input");
    NEED_READY(I);
    if (!cfg_interp) {
        EXPECT(&I.env, F.SetRealInputDerivatives(I.c, real_in.v, 1, &one, &d), fmi2Error);
        goto done;
    }
    EXPECT(&I.env, F.SetRealInputDerivatives(I.c, real_in.v, 1, &one, &d), fmi2OK);
    CHECK(run_steps(I.c, &t, 0, 3), "steps with an input derivative set failed (%s)", I.env.last);
    EXPECT(&I.env, F.SetRealInputDerivatives(I.c, real_in.v, 1, &two, &d), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.SetRealInputDerivatives(I.c, real_in.v, 1, NULL, &d), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.SetRealInputDerivatives(I.c, &bad, 1, &one, &d), fmi2Error);
    drop(&I); NEED_READY(I);
    EXPECT(&I.env, F.Terminate(I.c), fmi2OK);
    EXPECT(&I.env, F.SetRealInputDerivatives(I.c, real_in.v, 1, &one, &d), fmi2Error); /* Terminated */
done: drop(&I);
}

typedef struct { const char *name; void (*fn)(void); } Case;
static const Case CASES[] = {
#define C(n) {#n, c_##n}
    C(inst_wrong_guid), C(inst_null_guid), C(inst_model_exchange), C(inst_invalid_fmutype),
    C(inst_empty_name), C(inst_null_name), C(inst_null_callbacks), C(inst_null_logger),
    C(inst_two_same_name), C(free_null), C(null_component), C(version_platform),
    C(dostep_before_init), C(dostep_in_init_mode), C(enter_init_twice), C(exit_init_without_enter),
    C(exit_init_twice), C(setup_after_init), C(getreal_in_instantiated), C(set_fixed_param_after_init),
    C(set_fixed_param_in_init), C(set_tunable_after_init), C(set_output_after_init),
    C(getreal_after_terminate), C(setreal_after_terminate), C(dostep_after_terminate),
    C(double_terminate), C(terminate_in_instantiated), C(reset_then_reinit), C(reset_while_stepping),
    C(reset_in_instantiated), C(cancel_step_not_pending), C(error_state_then_reset),
    C(last_successful_time), C(getreal_unknown_vr), C(setreal_unknown_vr), C(getinteger_unknown_vr),
    C(getreal_on_integer_vr), C(getinteger_on_real_vr), C(getboolean_on_real_vr),
    C(getstring_on_real_vr), C(setinteger_on_real_vr), C(setreal_on_bool_vr), C(nvr0_null_arrays),
    C(null_vr_array), C(null_value_array_get), C(null_value_array_set), C(setreal_nan),
    C(setreal_inf), C(setreal_neg_inf), C(setstring_null), C(set_get_roundtrip),
    C(dostep_negative_h), C(dostep_zero_h), C(dostep_nan_h), C(dostep_huge_h), C(dostep_huge_input), C(dostep_wrong_point),
    C(dostep_inexact_point), C(dostep_past_stop), C(debug_logging_known), C(debug_logging_unknown),
    C(debug_logging_null_categories), C(error_logged_logging_off), C(fmustate_roundtrip),
    C(fmustate_serialize_roundtrip), C(fmustate_corrupted), C(fmustate_garbage),
    C(fmustate_fatal_state),
    C(serialize_small_buffer), C(free_null_fmustate), C(set_null_fmustate),
    C(log_format_safe), C(me_lifecycle), C(me_calls_out_of_state), C(me_null_arrays), C(me_wrong_nx_ni),
    C(me_nan_state), C(me_settime_backwards), C(me_cs_calls_on_me), C(me_calls_on_cs), C(me_fmustate),
    C(dirder_checked), C(dirder_null_arrays), C(dirder_wrong_state),
    C(output_derivatives_checked), C(input_derivatives_checked),
#undef C
};

/* Runs case i and reports it; returns its status (0 pass, 1 fail, 2 skip). */
static int run_case(size_t i) {
    g_status = 0;
    g_detail[0] = 0;
    g_unsafe_format = 0;
    CASES[i].fn();
    printf("CASE %s %s %s\n", CASES[i].name, g_status == 0 ? "PASS" : g_status == 1 ? "FAIL" : "SKIP", g_detail);
    fflush(stdout);
    return g_status;
}

#ifdef _WIN32
/* Windows has no fork: the cases run one after another in this process, without watchdog.
 * A crash ends the run; the test then names the cases that did not report. */
static int run_matrix(const char *only) {
    size_t n = sizeof CASES / sizeof CASES[0];
    for (size_t i = 0; i < n; i++) {
        if (only && strcmp(only, CASES[i].name) != 0) continue;
        if (run_case(i) == 1) g_failures++;
    }
    return g_failures ? 1 : 0;
}
#else
/* Each case runs in a forked child with a watchdog: a crash or a hang of the FMU is reported as
 * that case's failure and the other cases still run. */
static int run_matrix(const char *only) {
    size_t n = sizeof CASES / sizeof CASES[0];
    for (size_t i = 0; i < n; i++) {
        if (only && strcmp(only, CASES[i].name) != 0) continue;
        fflush(stdout);
        pid_t pid = fork();
        if (pid == 0) {
            alarm((unsigned)cfg_case_timeout);
            exit(run_case(i) == 1 ? 1 : 0);
        }
        int ws = 0;
        if (pid < 0 || waitpid(pid, &ws, 0) < 0) {
            printf("CASE %s FAIL could not fork\n", CASES[i].name);
            g_failures++;
        } else if (WIFSIGNALED(ws)) {
            int sig = WTERMSIG(ws);
            printf("CASE %s FAIL %s (signal %d)\n", CASES[i].name,
                   sig == SIGALRM ? "hung: no return within the watchdog time" : "crashed", sig);
            g_failures++;
        } else if (WEXITSTATUS(ws) != 0) {
            g_failures++;
        }
        fflush(stdout);
    }
    return g_failures ? 1 : 0;
}
#endif

/* ===================== concurrency ===================== */
typedef struct {
    int id;
    double *traj; /* steps x real_out.n */
    int ok;
    char err[1200];
    pthread_barrier_t *bar;
} Job;

static void *worker(void *p) {
    Job *j = (Job *)p;
    Env env = {0};
    fmi2CallbackFunctions cb;
    char name[32];
    snprintf(name, sizeof name, "thread%d", j->id);
    if (j->bar) pthread_barrier_wait(j->bar);
    fmi2Component c = inst_named(&env, &cb, name, 0);
    j->ok = 0;
    if (!c) { snprintf(j->err, sizeof j->err, "instantiate failed: %s", env.last); return NULL; }
    if (F.SetupExperiment(c, 0, 0.0, cfg_start, 0, 0.0) != fmi2OK || F.EnterInitializationMode(c) != fmi2OK ||
        F.ExitInitializationMode(c) != fmi2OK) {
        snprintf(j->err, sizeof j->err, "init failed: %s", env.last);
        F.FreeInstance(c);
        return NULL;
    }
    double t = cfg_start;
    for (int k = 0; k < cfg_steps; k++) {
        set_inputs(c, k);
        if (F.DoStep(c, t, cfg_h, 1) != fmi2OK) {
            snprintf(j->err, sizeof j->err, "doStep %d failed: %s", k, env.last);
            F.FreeInstance(c);
            return NULL;
        }
        t = cfg_start + (k + 1) * cfg_h;
        if (real_out.n && F.GetReal(c, real_out.v, real_out.n, j->traj + (size_t)k * real_out.n) != fmi2OK) {
            snprintf(j->err, sizeof j->err, "getReal failed: %s", env.last);
            F.FreeInstance(c);
            return NULL;
        }
    }
    F.Terminate(c);
    F.FreeInstance(c);
    j->ok = 1;
    return NULL;
}

static int run_concurrency(void) {
    int n = cfg_threads;
    size_t len = (size_t)cfg_steps * (real_out.n ? real_out.n : 1);
    Job ref = {0};
    ref.traj = calloc(len, sizeof(double));
    worker(&ref);
    if (!ref.ok) { printf("CONCURRENCY FAIL single instance: %s\n", ref.err); free(ref.traj); return 1; }
    Job *jobs = calloc((size_t)n, sizeof(Job));
    pthread_t *th = calloc((size_t)n, sizeof(pthread_t));
    pthread_barrier_t bar;
    pthread_barrier_init(&bar, NULL, (unsigned)n);
    for (int i = 0; i < n; i++) {
        jobs[i].id = i + 1;
        jobs[i].traj = calloc(len, sizeof(double));
        jobs[i].bar = &bar;
        pthread_create(&th[i], NULL, worker, &jobs[i]);
    }
    int bad = 0;
    for (int i = 0; i < n; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < n; i++) {
        if (!jobs[i].ok) { printf("CONCURRENCY FAIL thread %d: %s\n", i, jobs[i].err); bad = 1; }
        else if (memcmp(jobs[i].traj, ref.traj, len * sizeof(double)) != 0) {
            printf("CONCURRENCY FAIL thread %d differs from the single instance\n", i);
            bad = 1;
        }
        free(jobs[i].traj);
    }
    pthread_barrier_destroy(&bar);
    if (!bad) printf("CONCURRENCY PASS %d threads x %d steps x %zu outputs identical to one instance alone\n", n, cfg_steps, real_out.n);
    free(jobs); free(th); free(ref.traj);
    return bad;
}

/* ===================== cosim ===================== */
/* Two FMUs at a fixed communication step h, in the order of tests/python/cosim.py (and of
 * control/src/closed_loop.rs): FMU 1 (the plant: its outputs do not depend on its inputs) and
 * FMU 2 (the controller: direct feedthrough). Per step k, t_k = start + k h:
 *   out1 = FMU1.getReal; FMU2.setReal(in2 = out1); out2 = FMU2.getReal; print k, t_k, out1;
 *   FMU1.setReal(in1 = out2); FMU1.doStep(t_k, h); FMU2.doStep(t_k, h).
 * The printed values (%.17g: round-trip exact) are compared across platforms by the tests. */
static const char *cfg_so2, *cfg_guid2 = "", *cfg_res2 = "";
static VrList out1, in1, out2, in2;

static int parse_cosim_arg(const char *a) {
    const char *eq = strchr(a, '=');
    if (!eq) return 0;
    size_t k = (size_t)(eq - a);
    const char *v = eq + 1;
#define KEY(name) (k == strlen(name) && strncmp(a, name, k) == 0)
    if (KEY("so2")) cfg_so2 = v;
    else if (KEY("guid2")) cfg_guid2 = v;
    else if (KEY("res2")) cfg_res2 = v;
    else if (KEY("out1")) parse_list(&out1, v);
    else if (KEY("in1")) parse_list(&in1, v);
    else if (KEY("out2")) parse_list(&out2, v);
    else if (KEY("in2")) parse_list(&in2, v);
    else return 0;
#undef KEY
    return 1;
}

typedef __typeof__(F) Api; /* the entry points of one loaded binary */

static fmi2Component cosim_start(const Api *api, const char *name, const char *guid, const char *res,
                                 fmi2CallbackFunctions *cb, Env *env) {
    *cb = callbacks_for(env);
    fmi2Component c = api->Instantiate(name, fmi2CoSimulation, guid, res, cb, 0, 0);
    if (!c) return NULL;
    if (api->SetupExperiment(c, 0, 0.0, cfg_start, 0, 0.0) != fmi2OK || api->EnterInitializationMode(c) != fmi2OK ||
        api->ExitInitializationMode(c) != fmi2OK) {
        fprintf(stderr, "%s: initialization failed: %s\n", name, env->last);
        api->FreeInstance(c);
        return NULL;
    }
    return c;
}

static int run_cosim(void) {
    Api p, q;
    Env ep = {0}, eq = {0};
    fmi2CallbackFunctions cbp, cbq;
    double y1[MAXV], y2[MAXV];
    int rc = 1;
    if (!cfg_so2 || out1.n != in2.n || out2.n != in1.n || out1.n == 0 || out2.n == 0) {
        fprintf(stderr, "cosim needs so2= and out1/in2, out2/in1 lists of equal, non-zero lengths\n");
        return 2;
    }
    p = F;
    if (!load(cfg_so2)) return 2;
    q = F;
    fmi2Component a = cosim_start(&p, "plant", cfg_guid, cfg_res, &cbp, &ep);
    fmi2Component b = a ? cosim_start(&q, "controller", cfg_guid2, cfg_res2, &cbq, &eq) : NULL;
    if (!a || !b) goto done;
    for (int k = 0;; k++) {
        double t = cfg_start + k * cfg_h;
        if (p.GetReal(a, out1.v, out1.n, y1) != fmi2OK || q.SetReal(b, in2.v, in2.n, y1) != fmi2OK ||
            q.GetReal(b, out2.v, out2.n, y2) != fmi2OK) {
            fprintf(stderr, "step %d: exchange failed: %s | %s\n", k, ep.last, eq.last);
            goto done;
        }
        printf("COSIM %d %.17g", k, t);
        for (size_t j = 0; j < out1.n; j++) printf(" %.17g", y1[j]);
        printf("\n");
        if (k == cfg_steps) break;
        if (p.SetReal(a, in1.v, in1.n, y2) != fmi2OK || p.DoStep(a, t, cfg_h, 1) != fmi2OK ||
            q.DoStep(b, t, cfg_h, 1) != fmi2OK) {
            fprintf(stderr, "step %d: doStep failed: %s | %s\n", k, ep.last, eq.last);
            goto done;
        }
    }
    rc = 0;
done:
    if (b) { q.Terminate(b); q.FreeInstance(b); }
    if (a) { p.Terminate(a); p.FreeInstance(a); }
    return rc;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s matrix|concurrency|cosim|list key=value...\n", argv[0]);
        return 2;
    }
    if (strcmp(argv[1], "list") == 0) {
        for (size_t i = 0; i < sizeof CASES / sizeof CASES[0]; i++) printf("%s\n", CASES[i].name);
        return 0;
    }
    const char *only = NULL;
    for (int i = 2; i < argc; i++) {
        if (strncmp(argv[i], "only=", 5) == 0) only = argv[i] + 5;
        else if (!parse_arg(argv[i]) && !parse_cosim_arg(argv[i])) { fprintf(stderr, "bad argument %s\n", argv[i]); return 2; }
    }
    if (!cfg_so || !load(cfg_so)) return 2;
    if (strcmp(argv[1], "matrix") == 0) return run_matrix(only);
    if (strcmp(argv[1], "concurrency") == 0) return run_concurrency();
    if (strcmp(argv[1], "cosim") == 0) return run_cosim();
    fprintf(stderr, "unknown mode %s\n", argv[1]);
    return 2;
}
