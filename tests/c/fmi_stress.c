/* FMI stress driver, run under AddressSanitizer and UndefinedBehaviorSanitizer
 * against the sanitized FMU (ctest in build-asan): 10,000 instantiate /
 * initialise / step / free cycles (LeakSanitizer reports any leak at exit),
 * NULL pointers and zero-length arrays, bad values, state serialization and
 * two instances in two threads.  Usage: fmi_stress FMU_BINARY.so GUID (- for the built one) */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fmi2Functions.h"

/* the token of the FMU this program was built with (generated), used when
 * the GUID argument is "-" */
extern const char INST_TOKEN[];

#define EXPECT CHECK

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)name, (void)status, (void)category;
    if (env) ++*(int *)env;
    EXPECT(message != NULL && strlen(message) > 0);
}

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInit;
    fmi2ExitInitializationModeTYPE *ExitInit;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2DoStepTYPE *DoStep;
    fmi2ResetTYPE *Reset;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedSize;
    fmi2SerializeFMUstateTYPE *Serialize;
    fmi2DeSerializeFMUstateTYPE *DeSerialize;
    fmi2GetRealStatusTYPE *GetRealStatus;
    const char *guid;
} Api;

/* the FMU under test, loaded once by main */
static Api API;

static const fmi2ValueReference IN[4] = {1, 2, 3, 4}; /* V_B, x, v, a */
static const fmi2ValueReference OUT[6] = {101, 102, 106, 108, 116, 113};

static fmi2Component start(const Api *f, int *count, double x)
{
    static fmi2CallbackFunctions cb_template = {logger, calloc, free, NULL, NULL};
    fmi2CallbackFunctions cb = cb_template;
    cb.componentEnvironment = count;
    fmi2Component c = f->Instantiate("stress", fmi2CoSimulation, f->guid, "", &cb, fmi2False, fmi2False);
    if (!c) return NULL;
    f->SetupExperiment(c, fmi2True, 1e-8, 0.0, fmi2False, 0.0);
    f->EnterInit(c);
    const double in[4] = {0.0, x, 0.0, 0.0};
    f->SetReal(c, IN, 4, in);
    f->ExitInit(c);
    return c;
}

static void steps(const Api *f, fmi2Component c, double t0, int n, double h, double V, double v, double *out)
{
    for (int k = 0; k < n; ++k) {
        const double t = t0 + k * h;
        const double in[4] = {V, 0.02 + v * t, v, 0.0};
        f->SetReal(c, IN, 4, in);
        EXPECT(f->DoStep(c, t, h, fmi2True) <= fmi2Warning);
    }
    f->GetReal(c, OUT, 6, out);
}

typedef struct {
    const Api *f;
    double V;
    double out[6];
} ThreadJob;

static void *thread_run(void *arg)
{
    ThreadJob *j = arg;
    int count = 0;
    fmi2Component c = start(j->f, &count, 0.02);
    steps(j->f, c, 0.0, 2000, 0.005, j->V, 1e-3, j->out);
    j->f->FreeInstance(c);
    return NULL;
}

/* 10,000 instantiate / initialise / step / free cycles, states saved and restored: LeakSanitizer reports any leak at exit */
static void ten_thousand_life_cycles_leak_nothing(void)
{
    int count = 0;
    for (int i = 0; i < 10000; ++i) {
        fmi2Component c = start(&API, &count, 0.02);
        EXPECT(c != NULL);
        double out[6];
        steps(&API, c, 0.0, 3, 0.01, i % 100 == 0 ? 4000.0 : 0.0, 1e-3, out);
        if (i % 100 == 0) {
            fmi2FMUstate s = NULL;
            EXPECT(API.GetFMUstate(c, &s) == fmi2OK);
            EXPECT(API.Reset(c) == fmi2OK);
            EXPECT(API.SetFMUstate(c, s) == fmi2OK);
            EXPECT(API.FreeFMUstate(c, &s) == fmi2OK && s == NULL);
        }
        API.FreeInstance(c);
    }
}

/* NULL instance, NULL arrays, zero-length arrays */
static void null_instances_and_arrays_are_errors_and_empty_arrays_fine(void)
{
    EXPECT(API.DoStep(NULL, 0.0, 0.1, fmi2True) == fmi2Error);
    EXPECT(API.SetReal(NULL, IN, 1, NULL) == fmi2Error);
    API.FreeInstance(NULL);
    int count = 0;
    fmi2Component c = start(&API, &count, 0.02);
    double out[6], val = 0.0;
    EXPECT(API.GetReal(c, NULL, 1, out) == fmi2Error);
    EXPECT(API.GetReal(c, OUT, 1, NULL) == fmi2Error);
    EXPECT(API.GetReal(c, NULL, 0, NULL) == fmi2OK);
    EXPECT(API.SetReal(c, NULL, 0, NULL) == fmi2OK);
    EXPECT(API.GetFMUstate(c, NULL) == fmi2Error);
    EXPECT(API.SetFMUstate(c, NULL) == fmi2Error);
    EXPECT(API.GetRealStatus(c, fmi2LastSuccessfulTime, NULL) == fmi2Error);
    EXPECT(API.GetRealStatus(c, fmi2LastSuccessfulTime, &val) == fmi2OK);
    API.FreeInstance(c);
}

/* bad values: statuses, and never a NaN output */
static void bad_values_are_refused_and_no_output_is_ever_nan(void)
{
    int count = 0;
    fmi2Component c = start(&API, &count, 0.02);
    double out[6];
    const double bad_inputs[][4] = {{NAN, 0.02, 0, 0}, {0, INFINITY, 0, 0}, {0, -1.0, 0, 0}, {0, 0.5, 0, 0},
                                    {0, 0.02, NAN, 0}, {0, 0.02, 0, -INFINITY}, {1e9, 0.02, 0, 0}};
    /* after fmi2Discard the instance is in stepFailed, where only restoring a
     * state leads back (FMI 2.0.4, 4.2.4) */
    fmi2FMUstate before = NULL;
    EXPECT(API.GetFMUstate(c, &before) == fmi2OK);
    for (size_t k = 0; k < sizeof bad_inputs / sizeof bad_inputs[0]; ++k) {
        API.SetReal(c, IN, 4, bad_inputs[k]);
        const fmi2Status st = API.DoStep(c, 0.0, 0.01, fmi2True);
        EXPECT(st == fmi2Discard || (k == 6 && st == fmi2Warning));
        EXPECT(API.GetReal(c, OUT, 6, out) <= fmi2Warning);
        for (int i = 0; i < 6; ++i) EXPECT(isfinite(out[i]));
        if (st == fmi2Warning) break; /* 1 GV: a breakdown warning, the step is done */
        EXPECT(API.SetFMUstate(c, before) == fmi2OK);
    }
    EXPECT(API.FreeFMUstate(c, &before) == fmi2OK);
    EXPECT(API.DoStep(c, 0.0, -1.0, fmi2True) == fmi2Error);
    EXPECT(API.DoStep(c, 0.0, NAN, fmi2True) == fmi2Error);
    const fmi2ValueReference unknown = 424242;
    EXPECT(API.GetReal(c, &unknown, 1, out) == fmi2Error);
    const fmi2ValueReference enabled = 241;
    const fmi2Boolean three = 3;
    EXPECT(API.SetBoolean(c, &enabled, 1, &three) == fmi2Error);

    API.FreeInstance(c);
}

/* serialization: truncated, damaged, and a good round trip */
static void damaged_serializations_are_refused_and_a_good_one_restores(void)
{
    int count = 0;
    fmi2Component c = start(&API, &count, 0.02);
    fmi2FMUstate s = NULL;
    EXPECT(API.GetFMUstate(c, &s) == fmi2OK);
    size_t size = 0;
    EXPECT(API.SerializedSize(c, s, &size) == fmi2OK && size > 0);
    fmi2Byte *blob = malloc(size);
    EXPECT(API.Serialize(c, s, blob, size) == fmi2OK);
    fmi2FMUstate s2 = NULL;
    EXPECT(API.DeSerialize(c, blob, size - 1, &s2) == fmi2Error && s2 == NULL);
    EXPECT(API.DeSerialize(c, blob, 3, &s2) == fmi2Error && s2 == NULL);
    blob[size / 2] ^= 0x5a;
    EXPECT(API.DeSerialize(c, blob, size, &s2) == fmi2Error && s2 == NULL);
    blob[size / 2] ^= 0x5a;
    EXPECT(API.DeSerialize(c, blob, size, &s2) == fmi2OK && s2 != NULL);
    EXPECT(API.SetFMUstate(c, s2) == fmi2OK);
    API.FreeFMUstate(c, &s2);
    API.FreeFMUstate(c, &s);
    free(blob);
    API.FreeInstance(c);
}

/* two instances in two threads, each as a solo run */
static void two_instances_in_two_threads_run_as_each_alone(void)
{
    ThreadJob solo[2] = {{&API, 1000.0, {0}}, {&API, 4000.0, {0}}};
    thread_run(&solo[0]);
    thread_run(&solo[1]);
    ThreadJob par[2] = {{&API, 1000.0, {0}}, {&API, 4000.0, {0}}};
    pthread_t th[2];
    for (int i = 0; i < 2; ++i) pthread_create(&th[i], NULL, thread_run, &par[i]);
    for (int i = 0; i < 2; ++i) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; ++i) EXPECT(memcmp(solo[i].out, par[i].out, sizeof solo[i].out) == 0);
    EXPECT(solo[0].out[0] != solo[1].out[0]);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s FMU_BINARY.so GUID\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    #define SYM(field, name) *(void **)(&API.field) = dlsym(lib, name)
    SYM(Instantiate, "fmi2Instantiate");
    SYM(FreeInstance, "fmi2FreeInstance");
    SYM(SetupExperiment, "fmi2SetupExperiment");
    SYM(EnterInit, "fmi2EnterInitializationMode");
    SYM(ExitInit, "fmi2ExitInitializationMode");
    SYM(SetReal, "fmi2SetReal");
    SYM(GetReal, "fmi2GetReal");
    SYM(SetBoolean, "fmi2SetBoolean");
    SYM(DoStep, "fmi2DoStep");
    SYM(Reset, "fmi2Reset");
    SYM(GetFMUstate, "fmi2GetFMUstate");
    SYM(SetFMUstate, "fmi2SetFMUstate");
    SYM(FreeFMUstate, "fmi2FreeFMUstate");
    SYM(SerializedSize, "fmi2SerializedFMUstateSize");
    SYM(Serialize, "fmi2SerializeFMUstate");
    SYM(DeSerialize, "fmi2DeSerializeFMUstate");
    SYM(GetRealStatus, "fmi2GetRealStatus");
    API.guid = strcmp(argv[2], "-") == 0 ? INST_TOKEN : argv[2];
    EXPECT(API.Instantiate && API.DeSerialize && API.GetRealStatus);

    static const TestCase CASES[] = {
        CASE(ten_thousand_life_cycles_leak_nothing),
        CASE(null_instances_and_arrays_are_errors_and_empty_arrays_fine),
        CASE(bad_values_are_refused_and_no_output_is_ever_nan),
        CASE(damaged_serializations_are_refused_and_a_good_one_restores),
        CASE(two_instances_in_two_threads_run_as_each_alone),
    };
    const int rc = run_cases("fmi_stress", CASES, N_CASES(CASES), 1, argv);
    dlclose(lib);
    return rc;
}
