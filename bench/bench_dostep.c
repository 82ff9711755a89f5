/* Cost of fmi2DoStep on the default work cycle, timed from C with no Python
 * between steps: the FMU is loaded with dlopen like any FMI master does.
 *
 * Usage: bench_dostep FMU_BINARY.so GUID [repeats [tolerance [max_order [step]]]], GUID - for the
 * built one; with a step (s), only the default cycle at that communication step (for callgrind);
 *        bench_dostep FMU_BINARY.so GUID jump V h     (a voltage jump to V and back, for callgrind)
 *        bench_dostep FMU_BINARY.so GUID wall h R     (each doStep's wall time, the minimum of R runs)
 *        bench_dostep FMU_BINARY.so GUID calls h R    (set, doStep and get of every output per step)
 * Prints, for communication steps of 1 ms and 10 ms, the median ns per
 * doStep (inputs set before each), and CVODE's steps, RHS and Jacobian
 * evaluations and restarts per doStep. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

/* Under callgrind (DEA_STEP_DUMPS), the cost of each doStep is dumped on its
 * own (run with --toggle-collect=fmi2DoStep --combine-dumps=yes): the
 * per-step counts of ./build.sh bench.  Outside valgrind the macro does
 * nothing. */
#ifdef DEA_STEP_DUMPS
#include <valgrind/callgrind.h>
#define STEP_DONE() CALLGRIND_DUMP_STATS
#else
#define STEP_DONE() ((void)0)
#endif

/* the token of the FMU this program was built with (generated), used when
 * the GUID argument is "-" */
extern const char INST_TOKEN[];

#define LOAD(name)                                                     \
    name##TYPE *name = (name##TYPE *)dlsym(lib, #name);                \
    if (!name) {                                                       \
        fprintf(stderr, "missing %s in %s\n", #name, argv[1]);         \
        return 1;                                                      \
    }

static void quiet_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                         fmi2String category, fmi2String message, ...)
{
    (void)env, (void)name, (void)status, (void)category, (void)message;
}

/* The work cycle of deasim.scenarios.work_cycle_profiles: 6 kV stepped on at
 * t = 0, opening 14 -> 36 mm with a trapezoidal velocity (0.8 mm/s peak,
 * 0.5 s ramps), 0 V and closing back the same way. */
typedef struct {
    double x0, dist, v_max, t_acc, t_cruise, t_move;
} Cycle;

static Cycle make_cycle(double v_max)
{
    Cycle c = {0.014, 0.022, v_max, 0.5, 0.0, 0.0};
    c.t_cruise = (c.dist - c.v_max * c.t_acc) / c.v_max;
    c.t_move = 2.0 * c.t_acc + c.t_cruise;
    return c;
}

static void cycle_state(const Cycle *c, double t, double *x, double *v, double *a, double *V)
{
    const double acc = c->v_max / c->t_acc;
    const int closing = t >= c->t_move;
    const double tt = closing ? t - c->t_move : t, s = closing ? -1.0 : 1.0;
    const double start = closing ? c->x0 + c->dist : c->x0;
    double p, vel, ac;
    if (tt < c->t_acc) {
        p = 0.5 * acc * tt * tt, vel = acc * tt, ac = acc;
    } else if (tt < c->t_acc + c->t_cruise) {
        p = 0.5 * acc * c->t_acc * c->t_acc + c->v_max * (tt - c->t_acc), vel = c->v_max, ac = 0.0;
    } else if (tt < c->t_move) {
        const double r = c->t_move - tt;
        p = c->dist - 0.5 * acc * r * r, vel = acc * r, ac = -acc;
    } else {
        p = c->dist, vel = 0.0, ac = 0.0;
    }
    *x = start + s * p, *v = s * vel, *a = s * ac;
    *V = closing ? 0.0 : 6000.0;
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

typedef struct {
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInit;
    fmi2ExitInitializationModeTYPE *ExitInit;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2DoStepTYPE *DoStep;
    fmi2ResetTYPE *Reset;
} Api;

/* A run from rest at x0 with 0 V: reset, the tolerance and the highest BDF
 * order, initialised; 0, or 1 if the FMU refused. */
static int start_run(const Api *f, fmi2Component c, double tol, int max_order, double x0)
{
    const fmi2ValueReference in_vr[4] = {1, 2, 3, 4};
    const fmi2ValueReference order_vr = 302; /* solver.max_order */
    f->Reset(c);
    f->SetupExperiment(c, fmi2True, tol, 0.0, fmi2False, 0.0);
    f->SetInteger(c, &order_vr, 1, &max_order);
    f->EnterInit(c);
    const double init[4] = {0.0, x0, 0.0, 0.0};
    f->SetReal(c, in_vr, 4, init);
    return f->ExitInit(c) > fmi2Warning;
}

/* Runs the cycle `repeats` times at step h; prints the median cost per
 * doStep (or, with total, of the whole cycle) and the solver's counters. */
static int run_cycle(const Api *f, fmi2Component c, const Cycle *cyc, double h, int repeats, double tol,
                     int max_order, int total)
{
    const fmi2ValueReference in_vr[4] = {1, 2, 3, 4}; /* V_B, x, v, a */
    const fmi2ValueReference out_vr[1] = {101};       /* F_a */
    const fmi2ValueReference stat_vr[4] = {131, 132, 133, 134};
    const double t_end = 2.0 * cyc->t_move;
    const long n = (long)(t_end / h + 0.5);
    double *ns = malloc(sizeof(double) * (size_t)repeats);
    int stats[4] = {0};
    double fa = 0.0;
    for (int r = 0; r < repeats; ++r) {
        start_run(f, c, tol, max_order, cyc->x0);
        const double t0 = now_ns();
        for (long i = 0; i < n; ++i) {
            const double t = (double)i * h;
            double u[4];
            cycle_state(cyc, t, &u[1], &u[2], &u[3], &u[0]);
            f->SetReal(c, in_vr, 4, u);
            if (f->DoStep(c, t, h, fmi2True) > fmi2Warning) {
                fprintf(stderr, "fmi2DoStep failed at t = %g\n", t);
                free(ns);
                return 1;
            }
            STEP_DONE();
        }
        ns[r] = now_ns() - t0;
        f->GetReal(c, out_vr, 1, &fa);
        f->GetInteger(c, stat_vr, 4, stats);
    }
    qsort(ns, (size_t)repeats, sizeof(double), cmp);
    if (total)
        printf("%10g %12ld %10.2f ms in all (min %.2f, max %.2f) %9.3f cvode/step %7.3f rhs/step %7.4f jac/step, "
               "restarts %d\n", h, n, 1e-6 * ns[repeats / 2], 1e-6 * ns[0], 1e-6 * ns[repeats - 1],
               stats[0] / (double)n, stats[1] / (double)n, stats[2] / (double)n, stats[3]);
    else
        printf("%10g %12ld %10.0f %10.0f %10.0f %12.3f %12.3f %12.4f   (restarts %d, F_a(end) %.6g N)\n", h, n,
               ns[repeats / 2] / (double)n, ns[0] / (double)n, ns[repeats - 1] / (double)n, stats[0] / (double)n,
               stats[1] / (double)n, stats[2] / (double)n, stats[3], fa);
    free(ns);
    return 0;
}


/* A voltage jump at rest: x held at 14 mm, 0 V until 0.1 s, V from 0.1 s
 * to 1.1 s, 0 V again to 2.1 s, in steps of h; one dump per doStep under
 * callgrind (the cost of the steps around switching on and off). */
static int run_jump(const Api *f, fmi2Component c, double V, double h, double tol)
{
    const fmi2ValueReference in_vr[4] = {1, 2, 3, 4};
    if (start_run(f, c, tol, 5, 0.014)) return 1;
    const long n = (long)(2.1 / h + 0.5);
    for (long i = 0; i < n; ++i) {
        const double t = (double)i * h;
        const double u[4] = {t >= 0.1 - 0.5 * h && t < 1.1 - 0.5 * h ? V : 0.0, 0.014, 0.0, 0.0};
        f->SetReal(c, in_vr, 4, u);
        if (f->DoStep(c, t, h, fmi2True) > fmi2Warning) return fprintf(stderr, "fmi2DoStep failed at t = %g\n", t), 1;
        STEP_DONE();
    }
    printf("%ld steps of %g s: 0 V, %g V at 0.1 s, 0 V at 1.1 s\n", n, h, V);
    return 0;
}

/* The wall time of each doStep of the work cycle at step h: the minimum of
 * `repeats` runs for each step (a shared machine's interruptions fall out),
 * then the worst of those, where, the 99.99th percentile and the mean. */
static int run_wall(const Api *f, fmi2Component c, const Cycle *cyc, double h, int repeats, double tol)
{
    const fmi2ValueReference in_vr[4] = {1, 2, 3, 4};
    const long n = (long)(2.0 * cyc->t_move / h + 0.5);
    double *best = malloc(sizeof(double) * (size_t)n), *sorted = malloc(sizeof(double) * (size_t)n);
    if (!best || !sorted) return free(best), free(sorted), 1;
    for (long i = 0; i < n; ++i) best[i] = 1e300;
    for (int r = 0; r < repeats; ++r) {
        if (start_run(f, c, tol, 5, cyc->x0)) return free(best), free(sorted), 1;
        for (long i = 0; i < n; ++i) {
            const double t = (double)i * h;
            double u[4];
            cycle_state(cyc, t, &u[1], &u[2], &u[3], &u[0]);
            f->SetReal(c, in_vr, 4, u);
            const double t0 = now_ns();
            const fmi2Status st = f->DoStep(c, t, h, fmi2True);
            const double dt = now_ns() - t0;
            if (st > fmi2Warning) return fprintf(stderr, "fmi2DoStep failed at t = %g\n", t), free(best), free(sorted), 1;
            if (dt < best[i]) best[i] = dt;
        }
    }
    long worst = 0;
    double sum = 0.0;
    for (long i = 0; i < n; ++i) {
        sorted[i] = best[i], sum += best[i];
        if (best[i] > best[worst]) worst = i;
    }
    qsort(sorted, (size_t)n, sizeof(double), cmp);
    const long p = (long)(0.9999 * (double)(n - 1) + 0.5);
    printf("wall %g s steps: worst %.0f ns at t = %.3f s, p99.99 %.0f ns, mean %.0f ns (each step the minimum of %d "
           "runs)\n", h, best[worst], (double)worst * h, sorted[p], sum / (double)n, repeats);
    free(best), free(sorted);
    return 0;
}

/* The FMU's own cost of what the harness asks of it at every step: the
 * four inputs set, fmi2DoStep, and all 22 outputs read (as Actuator.run
 * does), over the work cycle at step h; the minimum over `repeats` runs of
 * the ns per step. */
static int run_calls(const Api *f, fmi2Component c, const Cycle *cyc, double h, int repeats, double tol)
{
    const fmi2ValueReference in_vr[4] = {1, 2, 3, 4};
    fmi2ValueReference out_vr[22];
    for (int i = 0; i < 22; ++i) out_vr[i] = (fmi2ValueReference)(101 + i);
    const long n = (long)(2.0 * cyc->t_move / h + 0.5);
    double best = 1e300, out[22];
    for (int r = 0; r < repeats; ++r) {
        if (start_run(f, c, tol, 5, cyc->x0)) return 1;
        const double t0 = now_ns();
        for (long i = 0; i < n; ++i) {
            const double t = (double)i * h;
            double u[4];
            cycle_state(cyc, t, &u[1], &u[2], &u[3], &u[0]);
            f->SetReal(c, in_vr, 4, u);
            if (f->DoStep(c, t, h, fmi2True) > fmi2Warning) return fprintf(stderr, "fmi2DoStep failed at t = %g\n", t), 1;
            f->GetReal(c, out_vr, 22, out);
        }
        const double per_step = (now_ns() - t0) / (double)n;
        if (per_step < best) best = per_step;
    }
    printf("calls %g s steps: %.0f ns per step (set 4 inputs, fmi2DoStep, get 22 outputs; the minimum of %d runs)\n",
           h, best, repeats);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s FMU_BINARY.so GUID [repeats]\n", argv[0]);
        return 2;
    }
    /* the other modes: `jump V h` and `wall h repeats` */
    const int jump = argc > 5 && strcmp(argv[3], "jump") == 0, wall = argc > 5 && strcmp(argv[3], "wall") == 0,
              calls = argc > 5 && strcmp(argv[3], "calls") == 0;
    const int other = jump || wall || calls;
    const int repeats = argc > 3 && !other ? atoi(argv[3]) : 5;
    const double tol = argc > 4 && !other ? atof(argv[4]) : 1e-6;
    const int max_order = argc > 5 && !other ? atoi(argv[5]) : 5;
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    LOAD(fmi2Instantiate) LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationMode) LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal)
    LOAD(fmi2GetReal) LOAD(fmi2GetInteger) LOAD(fmi2SetInteger) LOAD(fmi2DoStep) LOAD(fmi2Reset)

    fmi2CallbackFunctions cb = {quiet_logger, calloc, free, NULL, NULL};
    const char *guid = strcmp(argv[2], "-") == 0 ? INST_TOKEN : argv[2];
    fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed (GUID?)\n");
        return 1;
    }
    Api api = {fmi2SetupExperiment, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2SetReal,
               fmi2GetReal, fmi2GetInteger, fmi2SetInteger, fmi2DoStep, fmi2Reset};
    const Cycle cyc = make_cycle(0.8e-3);
    if (other) {
        const int rc = jump   ? run_jump(&api, c, atof(argv[4]), atof(argv[5]), tol)
                       : wall ? run_wall(&api, c, &cyc, atof(argv[4]), atoi(argv[5]), tol)
                              : run_calls(&api, c, &cyc, atof(argv[4]), atoi(argv[5]), tol);
        fmi2FreeInstance(c);
        dlclose(lib);
        return rc;
    }
    if (argc > 6) { /* one communication step only */
        const int rc = run_cycle(&api, c, &cyc, atof(argv[6]), repeats, tol, max_order, 0);
        fmi2FreeInstance(c);
        dlclose(lib);
        return rc;
    }
    printf("fmi2DoStep on the default work cycle (%.0f s, 6 kV, 14-36 mm, 0.8 mm/s), tolerance %g, "
           "max order %d, median of %d runs\n", 2.0 * cyc.t_move, tol, max_order, repeats);
    printf("%10s %12s %10s %10s %10s %12s %12s %12s\n", "step (s)", "doSteps", "ns/step", "min ns",
           "max ns", "cvode/step", "rhs/step", "jac/step");
    const double steps[2] = {1e-3, 1e-2};
    for (int k = 0; k < 2; ++k)
        if (run_cycle(&api, c, &cyc, steps[k], repeats, tol, max_order, 0)) return 1;
    /* large steps: a 100 s work cycle (0.444 mm/s peak) at 0.1 s steps, in all */
    const Cycle slow = make_cycle(0.022 / 49.5);
    printf("a %.0f s work cycle (%.3f mm/s peak) at 0.1 s steps:\n", 2.0 * slow.t_move, 1e3 * slow.v_max);
    if (run_cycle(&api, c, &slow, 0.1, repeats, tol, max_order, 1)) return 1;
    fmi2FreeInstance(c);
    dlclose(lib);
    return 0;
}
