/* The CVODE driver: every solver setting reaches CVODE, read back through
 * CVODE's own getters (solver_trace), and each limit ends an advance that
 * would otherwise go on: the largest step and the highest order bound what
 * CVODE takes; max_err_test_fails and max_conv_fails are the numbers of
 * failures CVODE allows itself before it gives up (SUNDIALS' defaults are 7
 * and 10; 0, which CVODE takes as "no limit" for the convergence failures,
 * is outside the instance's range); max_steps bounds the internal steps of
 * one advance.  And the dense solve that Model Exchange's restart estimate
 * uses (SUNDIALS' LU): a system that needs pivoting, and a singular one.
 * The quadratures against their closed forms, both where CVODE's internal
 * steps span many communication points (one Chebyshev fit per step) and
 * where each step lands on one (the two-point Gauss rule). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "solver.h"

typedef struct {
    int poisoned;   /* every evaluation fails (a recoverable error) */
    int noisy;      /* the rate jumps at t = 0.5 */
    long calls;
} Problem;

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Problem *p = user;
    ++p->calls;
    if (p->poisoned) return 1;
    if (p->noisy) { /* a jump of the rate at t = 0.5: the step across it fails the error test */
        ydot[0] = t < 0.5 ? 1e3 : -1e3;
        ydot[1] = -y[1];
        return 0;
    }
    ydot[0] = -y[0];
    ydot[1] = cos(t) - 0.1 * y[1];
    return 0;
}

static void jacobian(double t, const double *y, double *J, void *user)
{
    (void)t, (void)y;
    const Problem *p = user;
    J[0] = p->noisy ? 0.0 : -1.0, J[1] = 0.0, J[2] = 0.0, J[3] = p->noisy ? -1.0 : -0.1;
}

static Solver *make(Problem *p)
{
    SolverProblem prob = {2, 0, 0, rhs, jacobian, NULL, NULL, p};
    char msg[256];
    Solver *s = solver_create(&prob, msg, sizeof msg);
    CHECK(s != NULL);
    return s;
}

static int start(Solver *s, const SolverLimits *lim)
{
    const double y0[2] = {1.0, 0.0}, scale[2] = {1.0, 1.0};
    char msg[256];
    return solver_restart(s, 0.0, y0, scale, 1e-8, lim, 0, msg, sizeof msg);
}

static const SolverLimits DEFAULTS = {0.0, 100000, 5, 7, 10};

/* the largest step: every internal step within h_max, and many of them */
static void every_internal_step_stays_within_h_max(void)
{
    char msg[512];
    double y[2], t;
    int root;
    {
        Problem p = {0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.h_max = 1e-3;
        CHECK(start(s, &lim) == 0);
        double largest = 0.0;
        for (int k = 1; k <= 50; ++k) {
            y[0] = 1.0, y[1] = 0.0;
            CHECK(solver_advance(s, 1e-3 * k, 1e-3 * k, y, &t, &root, msg, sizeof msg) == 0);
            largest = fmax(largest, solver_trace(s).last_h);
        }
        CHECK(largest <= 1e-3 * (1.0 + 1e-12) && largest > 0.5e-3);
        CHECK(solver_stats(s).steps >= 50);
        solver_free(s);
    }
}

/* the highest order: a smooth problem climbs to 5 unless held at 2 */
static void the_order_climbs_to_max_order_and_no_further(void)
{
    char msg[512];
    double y[2], t;
    int root;
    for (int q = 1; q <= 5; q += 4) {
        Problem p = {0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.max_order = q == 1 ? 2 : 5;
        CHECK(start(s, &lim) == 0);
        int highest = 0;
        for (int k = 1; k <= 40; ++k) {
            CHECK(solver_advance(s, 0.25 * k, 0.25 * k, y, &t, &root, msg, sizeof msg) == 0);
            highest = solver_trace(s).last_order > highest ? solver_trace(s).last_order : highest;
        }
        CHECK(highest == lim.max_order);
        solver_free(s);
    }
}

/* the error-test failures: the step across a jump of the rate fails the error test; allowed one failure, CVODE gives up at the first; allowed ten, it goes through */
static void max_err_test_fails_limits_the_error_test_failures(void)
{
    char msg[512];
    double y[2], t;
    int root;
    for (int n = 1; n <= 10; n += 9) {
        Problem p = {0, 1, 0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.max_err_test_fails = n;
        CHECK(start(s, &lim) == 0);
        const int failed = solver_advance(s, 1.0, 1.0, y, &t, &root, msg, sizeof msg) != 0;
        CHECK(failed == (n == 1));
        if (n == 1) CHECK(solver_trace(s).err_test_fails == 1 && strstr(msg, "error test failed") != NULL);
        else CHECK(solver_trace(s).err_test_fails >= 2);
        solver_free(s);
    }
}

/* the convergence failures: a rate that cannot be evaluated fails each attempt, and CVODE gives up after exactly N */
static void max_conv_fails_limits_the_convergence_failures(void)
{
    char msg[512];
    double y[2], t;
    int root;
    for (int n = 1; n <= 10; n += 3) {
        Problem p = {0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.max_conv_fails = n;
        CHECK(start(s, &lim) == 0);
        CHECK(solver_advance(s, 0.01, 0.01, y, &t, &root, msg, sizeof msg) == 0);
        const long before = solver_trace(s).conv_fails;
        p.poisoned = 1;
        CHECK(solver_advance(s, 1.0, 1.0, y, &t, &root, msg, sizeof msg) != 0);
        CHECK(solver_trace(s).conv_fails - before == n);
        solver_free(s);
    }
}

/* the internal steps of one advance */
static void max_steps_limits_the_internal_steps_of_one_advance(void)
{
    char msg[512];
    double y[2], t;
    int root;
    {
        Problem p = {0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.h_max = 1e-3, lim.max_steps = 40;
        CHECK(start(s, &lim) == 0);
        CHECK(solver_advance(s, 0.019, 0.019, y, &t, &root, msg, sizeof msg) == 0); /* about 30 steps */
        CHECK(solver_advance(s, 0.1, 0.1, y, &t, &root, msg, sizeof msg) != 0);  /* 81 at h_max */
        CHECK(strstr(msg, "solver.max_steps = 40") != NULL);
        solver_free(s);
    }
}

/* a step that cannot move the time ends the advance at once */
static void a_step_that_cannot_move_the_time_ends_the_advance(void)
{
    char msg[512];
    double y[2], t;
    int root;
    {
        Problem p = {0};
        Solver *s = make(&p);
        SolverLimits lim = DEFAULTS;
        lim.h_max = 1e-300; /* the instance refuses it; the driver must still end */
        const double y0[2] = {1.0, 0.0}, scale[2] = {1.0, 1.0};
        CHECK(solver_restart(s, 1e6, y0, scale, 1e-8, &lim, 0, msg, sizeof msg) == 0);
        const long calls = p.calls;
        CHECK(solver_advance(s, 1e6 + 1.0, 1e6 + 1.0, y, &t, &root, msg, sizeof msg) != 0);
        CHECK(strstr(msg, "no progress") != NULL);
        CHECK(p.calls - calls < 100);
        solver_free(s);
    }
}

/* the dense solve: x = (1, -2, 3) of a system whose first pivot is 0 */
static void the_dense_solve_pivots_and_refuses_a_singular_system(void)
{
    {
        const double A[9] = {0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 2.0};
        double b[3] = {0.0 * 1 + 2.0 * -2 + 1.0 * 3, 1.0 - 2.0 + 3.0, 4.0 + 2.0 + 6.0};
        double A_kept[9];
        memcpy(A_kept, A, sizeof A);
        CHECK(solver_dense_solve(3, A, b) == 0);
        CHECK_CLOSE(b[0], 1.0, 1e-14, 1e-14);
        CHECK_CLOSE(b[1], -2.0, 1e-14, 1e-14);
        CHECK_CLOSE(b[2], 3.0, 1e-14, 1e-14);
        CHECK(memcmp(A, A_kept, sizeof A) == 0);
        const double singular[4] = {1.0, 2.0, 2.0, 4.0};
        double c[2] = {1.0, 1.0};
        CHECK(solver_dense_solve(2, singular, c) == -1);
        CHECK(solver_dense_solve(SOLVER_MAX_STATES + 1, A, b) == -1);
    }
}

/* quadratures of y0 = exp(-t): y0, y0^2 and t y0 */
static void quad_rates(double t, const double *y, double *r, void *user)
{
    (void)user;
    r[0] = y[0];
    r[1] = y[0] * y[0];
    r[2] = t * y[0];
}

static void run_quadratures(double lookahead, double *worst, long *steps, long *points)
{
    Problem p = {0, 0, 0};
    SolverProblem prob = {2, 3, 0, rhs, jacobian, quad_rates, NULL, &p};
    char msg[256];
    Solver *s = solver_create(&prob, msg, sizeof msg);
    CHECK(s != NULL);
    const double y0[5] = {1.0, 0.0, 0.0, 0.0, 0.0}, scale[5] = {1.0, 1.0, 1.0, 1.0, 1.0};
    CHECK(solver_restart(s, 0.0, y0, scale, 1e-10, &DEFAULTS, 0, msg, sizeof msg) == 0);
    double y[5];
    memcpy(y, y0, sizeof y);
    *worst = 0.0;
    *points = 0;
    for (int k = 1; k <= 5000; ++k) {
        const double t = 1e-3 * k;
        double reached;
        int root;
        CHECK(solver_advance(s, t, t + lookahead, y, &reached, &root, msg, sizeof msg) == 0);
        const double e = exp(-t);
        const double exact[3] = {1.0 - e, 0.5 * (1.0 - e * e), 1.0 - (1.0 + t) * e};
        for (int i = 0; i < 3; ++i) *worst = fmax(*worst, fabs(y[2 + i] - exact[i]));
        ++*points;
    }
    *steps = solver_stats(s).steps;
    solver_free(s);
}

static void the_quadratures_follow_their_closed_forms(void)
{
    double spanning, landing;
    long steps_spanning, steps_landing, points;
    run_quadratures(1.0, &spanning, &steps_spanning, &points);
    run_quadratures(0.0, &landing, &steps_landing, &points);
    /* CVODE's steps spanned many points in the first run, one each in the second */
    CHECK(steps_spanning * 10 < points);
    CHECK(steps_landing >= points);
    /* y0 itself is within about 1e-9 at rtol 1e-10; its integrals as close */
    CHECK(spanning < 1e-8);
    CHECK(landing < 1e-8);
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(every_internal_step_stays_within_h_max),
        CASE(the_order_climbs_to_max_order_and_no_further),
        CASE(max_err_test_fails_limits_the_error_test_failures),
        CASE(max_conv_fails_limits_the_convergence_failures),
        CASE(max_steps_limits_the_internal_steps_of_one_advance),
        CASE(a_step_that_cannot_move_the_time_ends_the_advance),
        CASE(the_dense_solve_pivots_and_refuses_a_singular_system),
        CASE(the_quadratures_follow_their_closed_forms),
    };
    return run_cases("cvode_driver", CASES, N_CASES(CASES), argc, argv);
}
