/* The position-control scenario (deasim run position-control) as a DSP runs
 * it: a PI controller on V_B at a fixed 1 kHz, one FMI 2 Co-Simulation step
 * of ConstantForceDEA_Load per period, each period started at its absolute
 * deadline (clock_nanosleep).  It reports each step's cost (set the inputs,
 * fmi2DoStep, get the outputs) against the 1 ms deadline: the worst, the
 * 99.99th percentile, the mean and the misses.
 *
 * The controller is deasim.experiments.load_scenarios.position_control's,
 * operation for operation, so the run is that scenario's bit for bit
 * (tests/python/test_examples.py): hold x_set = 25 mm against load.F0 =
 * 1.5 N and a damper load.c = 3 N.s/m, steps of F_ext (+0.3 N at 1 s, -0.3 N
 * at 2 s, 0 at 3 s), the set point to 28 mm at 4 s and back at 5 s; V_B in
 * [0, 6 kV], slewing at most 20 kV/s, the integrator held while limited.
 *
 * Usage: position_control_1khz BINARY.so TOKEN V0 [--no-wait] [--csv FILE]
 *   V0: the equilibrium voltage at x_set (run_position_control_1khz.py
 *   computes it); --no-wait: as fast as possible, not at 1 kHz. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define PERIOD_NS 1000000L /* 1 kHz */

static void quiet(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                  fmi2String message, ...)
{
    (void)env, (void)name, (void)category;
    if (status > fmi2Warning) fprintf(stderr, "FMU: %s\n", message);
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e9 * (double)ts.tv_sec + (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The scenario's piecewise-constant schedules, right-continuous as
 * deasim's profiles: the load's steps and the set point. */
static double external_force(double t) { return t >= 3.0 ? 0.0 : t >= 2.0 ? -0.3 : t >= 1.0 ? 0.3 : 0.0; }
static double set_point(double t) { return t >= 5.0 ? 0.025 : t >= 4.0 ? 0.028 : 0.025; }

typedef struct {
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2DoStepTYPE *DoStep;
} Api;

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: %s BINARY.so TOKEN V0 [--no-wait] [--csv FILE]\n", argv[0]);
        return 2;
    }
    int wait = 1;
    const char *csv = NULL;
    for (int i = 4; i < argc; ++i) {
        if (strcmp(argv[i], "--no-wait") == 0) wait = 0;
        else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc) csv = argv[++i];
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) return fprintf(stderr, "dlopen: %s\n", dlerror()), 1;
#define SYM(type, name) type *name = (type *)dlsym(lib, #name)
    SYM(fmi2InstantiateTYPE, fmi2Instantiate);
    SYM(fmi2SetupExperimentTYPE, fmi2SetupExperiment);
    SYM(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode);
    SYM(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode);
    SYM(fmi2FreeInstanceTYPE, fmi2FreeInstance);
    const Api f = {(fmi2SetRealTYPE *)dlsym(lib, "fmi2SetReal"), (fmi2GetRealTYPE *)dlsym(lib, "fmi2GetReal"),
                   (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep")};
    if (!fmi2Instantiate || !f.DoStep) return fprintf(stderr, "not an FMI 2 binary\n"), 1;
    fmi2CallbackFunctions cb = {quiet, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("rt", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
    if (!c) return fprintf(stderr, "fmi2Instantiate failed (token?)\n"), 1;

    const double dt = 1e-3, t_end = 6.0, x_set = 0.025, V0 = atof(argv[3]);
    const double Kp = 5e5, Ki = 5e6, V_max = 6000.0, slew = 20000.0;
    const fmi2ValueReference in_vr[2] = {1, 2};              /* V_B, F_ext */
    const fmi2ValueReference param_vr[3] = {275, 274, 261};  /* load.F0, load.c, x_start */
    const fmi2ValueReference out_vr[2] = {161, 101};         /* x, F_a */
    const double params[3] = {1.5, 3.0, x_set};
    fmi2SetupExperiment(c, fmi2True, 1e-8, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    f.SetReal(c, param_vr, 3, params);
    const double in0[2] = {V0, 0.0};
    f.SetReal(c, in_vr, 2, in0);
    if (fmi2ExitInitializationMode(c) > fmi2Warning) return fprintf(stderr, "initialisation failed\n"), 1;

    const long n = (long)(t_end / dt + 0.5);
    double *cost = malloc(sizeof(double) * (size_t)n), *sorted = malloc(sizeof(double) * (size_t)n);
    FILE *out = csv ? fopen(csv, "w") : NULL;
    if (!cost || !sorted || (csv && !out)) return fprintf(stderr, "cannot allocate or open %s\n", csv), 1;
    if (out) fprintf(out, "time,x_set,x,V_B,F_ext,error,F_a\n");
    double y[2];
    f.GetReal(c, out_vr, 2, y);
    if (out) fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", 0.0, x_set, y[0], V0, 0.0, 0.0, y[1]);
    double integral = V0 / Ki, V = V0, t_fmu = 0.0;
    long misses = 0;
    struct timespec deadline;
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    for (long k = 0; k < n; ++k) {
        if (wait) { /* this period starts at its deadline */
            deadline.tv_nsec += PERIOD_NS;
            if (deadline.tv_nsec >= 1000000000L) deadline.tv_nsec -= 1000000000L, ++deadline.tv_sec;
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL);
        }
        const double t = (double)k * dt;
        const double err = set_point(t) - y[0];
        const double wanted = Kp * err + Ki * (integral + err * dt);
        const double V_new = fmin(fmax(wanted, fmax(0.0, V - slew * dt)), fmin(V_max, V + slew * dt));
        if (V_new == wanted) integral += err * dt; /* not limited: integrate (no wind-up) */
        V = V_new;
        const double F = external_force(t);
        const double start = now_ns();
        const double in[2] = {V, F};
        f.SetReal(c, in_vr, 2, in);
        if (f.DoStep(c, t_fmu, dt, fmi2True) > fmi2Warning) return fprintf(stderr, "step failed at %g s\n", t), 1;
        f.GetReal(c, out_vr, 2, y);
        cost[k] = now_ns() - start;
        t_fmu += dt;
        misses += cost[k] > (double)PERIOD_NS;
        if (out)
            fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t + dt, set_point(t), y[0], V, F, err, y[1]);
    }
    long worst = 0;
    double sum = 0.0;
    for (long k = 0; k < n; ++k) {
        sorted[k] = cost[k], sum += cost[k];
        if (cost[k] > cost[worst]) worst = k;
    }
    qsort(sorted, (size_t)n, sizeof(double), cmp);
    printf("%ld periods of 1 ms%s: step cost worst %.1f us (at t = %.3f s), p99.99 %.1f us, mean %.2f us; "
           "deadline 1000 us: %ld misses\n", n, wait ? " at 1 kHz" : " (not waiting)", 1e-3 * cost[worst],
           (double)worst * dt, 1e-3 * sorted[(long)(0.9999 * (double)(n - 1) + 0.5)], 1e-3 * sum / (double)n, misses);
    if (out) fclose(out);
    free(cost), free(sorted);
    fmi2FreeInstance(c);
    dlclose(lib);
    return 0;
}
