/* Runs the default 6 kV work cycle on one FMU binary, FMI 2 or FMI 3
 * Co-Simulation, and prints what every platform's binary must agree on:
 * a digest of every output's bits at every 1 ms step, the outputs at the end
 * in hexadecimal floating point, and the solver's counters.  Built for each
 * target (Linux x86_64 and aarch64, Windows x86_64), it loads the binary the
 * way an FMI master on that platform does, so that each binary runs where it
 * is meant to: natively, under wine64, under qemu-aarch64.
 *
 * Usage: run_cycle FMI_VERSION(2|3) BINARY TOKEN [tolerance]
 *        run_cycle FMI_VERSION(2|3) BINARY TOKEN any SECONDS VR...
 * The second form drives any of the project's FMUs at its default inputs for
 * SECONDS in 1 ms steps and digests the Real outputs VR... (the load FMU
 * moving under the film's and the frame's forces, the spring-damper at rest).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
#endif

#include "fmi2Functions.h"
#include "fmi3Functions.h"

/* Built as run_cycle_steps (natively, with valgrind's header), the cost of
 * each doStep is dumped on its own under callgrind: the per-step counts of
 * the load FMU in ./build.sh bench.  Otherwise the macro does nothing. */
#ifdef DEA_STEP_DUMPS
#include <valgrind/callgrind.h>
#define STEP_DONE() CALLGRIND_DUMP_STATS
#else
#define STEP_DONE() ((void)0)
#endif

#define NOUT 22 /* the first FMU's Real outputs, value references 101 to 122 */

static void log2_quiet(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                       fmi2String message, ...)
{
    (void)env, (void)name, (void)status, (void)category, (void)message;
}

static void log3_quiet(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env, (void)status, (void)category, (void)message;
}

/* The work cycle of deasim.scenarios.work_cycle_profiles (bench_dostep.c's). */
static void cycle_state(double t, double u[4])
{
    const double x0 = 0.014, dist = 0.022, v_max = 0.8e-3, t_acc = 0.5;
    const double t_cruise = (dist - v_max * t_acc) / v_max, t_move = 2.0 * t_acc + t_cruise;
    const double acc = v_max / t_acc;
    const int closing = t >= t_move;
    const double tt = closing ? t - t_move : t, s = closing ? -1.0 : 1.0;
    double p, vel, ac;
    if (tt < t_acc) p = 0.5 * acc * tt * tt, vel = acc * tt, ac = acc;
    else if (tt < t_acc + t_cruise) p = 0.5 * acc * t_acc * t_acc + v_max * (tt - t_acc), vel = v_max, ac = 0.0;
    else if (tt < t_move) {
        const double r = t_move - tt;
        p = dist - 0.5 * acc * r * r, vel = acc * r, ac = -acc;
    } else p = dist, vel = 0.0, ac = 0.0;
    u[0] = closing ? 0.0 : 6000.0; /* V_B */
    u[1] = (closing ? x0 + dist : x0) + s * p, u[2] = s * vel, u[3] = s * ac;
}

static uint64_t fnv(uint64_t h, const double *v, size_t n)
{
    const unsigned char *p = (const unsigned char *)v;
    for (size_t i = 0; i < n * sizeof(double); ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

#define NEED(lib, type, name)                                          \
    type *name = (type *)symbol(lib, #name);                           \
    if (!name) {                                                       \
        fprintf(stderr, "missing %s\n", #name);                        \
        return 1;                                                      \
    }

static void track_peaks(double *peak, const double *out, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        const double magnitude = out[i] < 0.0 ? -out[i] : out[i];
        if (magnitude > peak[i]) peak[i] = magnitude;
    }
}

/* One run's settings and what it gathers. */
typedef struct {
    int any;              /* drive no input: the FMU at its defaults */
    double tol, h;
    long n;               /* steps of h */
    fmi2ValueReference out_vr[NOUT];
    size_t nout;
    double out[NOUT], peak[NOUT]; /* the last outputs, the largest |output| over the run */
    int stats[4];
    uint64_t digest;
} Run;

static const fmi2ValueReference IN_VR[4] = {1, 2, 3, 4}; /* V_B, x, v, a */
static const fmi2ValueReference STAT_VR[4] = {131, 132, 133, 134};

static void after_step(Run *r)
{
    STEP_DONE();
    r->digest = fnv(r->digest, r->out, r->nout);
    track_peaks(r->peak, r->out, r->nout);
}

static int run_fmi2(Library lib, const char *token, Run *r)
{
    NEED(lib, fmi2InstantiateTYPE, fmi2Instantiate)
    NEED(lib, fmi2SetupExperimentTYPE, fmi2SetupExperiment)
    NEED(lib, fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode)
    NEED(lib, fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode)
    NEED(lib, fmi2SetRealTYPE, fmi2SetReal)
    NEED(lib, fmi2GetRealTYPE, fmi2GetReal)
    NEED(lib, fmi2GetIntegerTYPE, fmi2GetInteger)
    NEED(lib, fmi2DoStepTYPE, fmi2DoStep)
    NEED(lib, fmi2FreeInstanceTYPE, fmi2FreeInstance)
    fmi2CallbackFunctions cb = {log2_quiet, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("run", fmi2CoSimulation, token, "", &cb, fmi2False, fmi2False);
    if (!c) return fprintf(stderr, "fmi2Instantiate failed\n"), 1;
    double u[4];
    fmi2SetupExperiment(c, fmi2True, r->tol, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    cycle_state(0.0, u);
    if (!r->any) fmi2SetReal(c, IN_VR, 4, u);
    if (fmi2ExitInitializationMode(c) > fmi2Warning) return fprintf(stderr, "initialisation failed\n"), 1;
    for (long i = 0; i < r->n; ++i) {
        const double t = (double)i * r->h;
        cycle_state(t, u);
        if (!r->any) fmi2SetReal(c, IN_VR, 4, u);
        if (fmi2DoStep(c, t, r->h, fmi2True) > fmi2Warning) return fprintf(stderr, "step failed at %g\n", t), 1;
        fmi2GetReal(c, r->out_vr, r->nout, r->out);
        after_step(r);
    }
    fmi2GetInteger(c, STAT_VR, 4, r->stats);
    fmi2FreeInstance(c);
    return 0;
}

static int run_fmi3(Library lib, const char *token, Run *r)
{
    NEED(lib, fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation)
    NEED(lib, fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode)
    NEED(lib, fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode)
    NEED(lib, fmi3SetFloat64TYPE, fmi3SetFloat64)
    NEED(lib, fmi3GetFloat64TYPE, fmi3GetFloat64)
    NEED(lib, fmi3GetInt32TYPE, fmi3GetInt32)
    NEED(lib, fmi3DoStepTYPE, fmi3DoStep)
    NEED(lib, fmi3FreeInstanceTYPE, fmi3FreeInstance)
    fmi3Instance c = fmi3InstantiateCoSimulation("run", token, "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                                 NULL, log3_quiet, NULL);
    if (!c) return fprintf(stderr, "fmi3InstantiateCoSimulation failed\n"), 1;
    double u[4];
    fmi3EnterInitializationMode(c, fmi3True, r->tol, 0.0, fmi3False, 0.0);
    cycle_state(0.0, u);
    if (!r->any) fmi3SetFloat64(c, IN_VR, 4, u, 4);
    if (fmi3ExitInitializationMode(c) > fmi3Warning) return fprintf(stderr, "initialisation failed\n"), 1;
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    for (long i = 0; i < r->n; ++i) {
        const double t = (double)i * r->h;
        cycle_state(t, u);
        if (!r->any) fmi3SetFloat64(c, IN_VR, 4, u, 4);
        if (fmi3DoStep(c, t, r->h, fmi3True, &ev, &term, &early, &last) > fmi3Warning)
            return fprintf(stderr, "step failed at %g\n", t), 1;
        fmi3GetFloat64(c, r->out_vr, r->nout, r->out, r->nout);
        after_step(r);
    }
    fmi3GetInt32(c, STAT_VR, 4, r->stats, 4);
    fmi3FreeInstance(c);
    return 0;
}

static void report(const Run *r)
{
    const double *out = r->out, *peak = r->peak;
    const int *st = r->stats;
    printf("digest %016llx over %ld steps of 1 ms\n", (unsigned long long)r->digest, r->n);
    if (r->any) {
        for (size_t i = 0; i < r->nout; ++i) printf("%sy%u %.17g", i ? " " : "", (unsigned)r->out_vr[i], out[i]);
        printf("\npeak");
        for (size_t i = 0; i < r->nout; ++i) printf(" y%u %.17g", (unsigned)r->out_vr[i], peak[i]);
        printf("\nsolver steps %d rhs %d jac %d restarts %d\n", st[0], st[1], st[2], st[3]);
        return;
    }
    printf("F_a %a F_f %a q %a i_B %a E_B %a\n", out[0], out[1], out[5], out[7], out[15]);
    printf("F_a %.17g F_f %.17g q %.17g i_B %.17g E_B %.17g\n", out[0], out[1], out[5], out[7], out[15]);
    printf("peak F_a %.17g F_f %.17g q %.17g i_B %.17g E_B %.17g\n", peak[0], peak[1], peak[5], peak[7], peak[15]);
    printf("solver steps %d rhs %d jac %d restarts %d\n", st[0], st[1], st[2], st[3]);
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: %s 2|3 BINARY TOKEN [tolerance]\n", argv[0]);
        return 2;
    }
    Run r = {.digest = 1469598103934665603ull, .h = 1e-3};
    /* "any": no inputs of the work cycle, the outputs named on the command line */
    r.any = argc > 4 && strcmp(argv[4], "any") == 0;
    r.tol = argc > 4 && !r.any ? atof(argv[4]) : 1e-6;
    Library lib = open_library(argv[2]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[2]);
        return 1;
    }
    r.nout = NOUT;
    for (int i = 0; i < NOUT; ++i) r.out_vr[i] = (fmi2ValueReference)(101 + i);
    if (r.any) {
        r.nout = 0;
        for (int i = 6; i < argc && r.nout < NOUT; ++i) r.out_vr[r.nout++] = (fmi2ValueReference)atoi(argv[i]);
    }
    const double t_end = r.any ? (argc > 5 ? atof(argv[5]) : 1.0) : 56.0;
    r.n = (long)(t_end / r.h + 0.5);
    const int failed = strcmp(argv[1], "3") == 0 ? run_fmi3(lib, argv[3], &r) : run_fmi2(lib, argv[3], &r);
    if (failed) return failed;
    report(&r);
    return 0;
}
