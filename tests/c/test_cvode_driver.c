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
    SolverProblem prob = {2, 0, 0, rhs, jacobian, NULL, NULL, p, NULL};
    char msg[256];
    Solver *s = solver_create(&prob, msg, sizeof msg);
    CHECK(s != NULL);
    return s;
}

static int start(Solver *s, const SolverLimits *lim)
{
    const double y0[2] = {1.0, 0.0}, scale[2] = {1.0, 1.0};
    char msg[256];
    return solver_restart(s, 0.0, y0, scale, 1e-8, lim, 0, NULL, msg, sizeof msg);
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
        CHECK(solver_restart(s, 1e6, y0, scale, 1e-8, &lim, 0, NULL, msg, sizeof msg) == 0);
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
    SolverProblem prob = {2, 3, 0, rhs, jacobian, quad_rates, NULL, &p, NULL};
    char msg[256];
    Solver *s = solver_create(&prob, msg, sizeof msg);
    CHECK(s != NULL);
    const double y0[5] = {1.0, 0.0, 0.0, 0.0, 0.0}, scale[5] = {1.0, 1.0, 1.0, 1.0, 1.0};
    CHECK(solver_restart(s, 0.0, y0, scale, 1e-10, &DEFAULTS, 0, NULL, msg, sizeof msg) == 0);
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

/* A fast linear mode (SolverFastMode): y0' = -lambda(t) y0 + f(t) with
 * lambda of 1e4 /s, beside a slow state y1' = cos t - 0.1 y1 that does not
 * depend on it, and the quadratures of y0 and y0^2. */
typedef struct {
    int varying; /* lambda = L (1 + 0.2 t) and f = L cos(5 t); else L and L sin(5 t) */
    double L;
} FastProblem;

static double fast_lambda(double t, void *user)
{
    const FastProblem *p = user;
    return p->varying ? p->L * (1.0 + 0.2 * t) : p->L;
}

static int fast_rhs(double t, const double *y, double *ydot, void *user)
{
    const FastProblem *p = user;
    ydot[0] = -fast_lambda(t, user) * y[0] + p->L * (p->varying ? cos(5.0 * t) : sin(5.0 * t));
    ydot[1] = cos(t) - 0.1 * y[1];
    return 0;
}

static void fast_jacobian(double t, const double *y, double *J, void *user)
{
    (void)y;
    J[0] = -fast_lambda(t, user), J[1] = 0.0, J[2] = 0.0, J[3] = -0.1;
}

static void fast_quad_rates(double t, const double *y, double *r, void *user)
{
    (void)t, (void)user;
    r[0] = y[0];
    r[1] = y[0] * y[0];
}

static void fast_roots(double t, const double *y, double *g, void *user)
{
    (void)t, (void)user;
    g[0] = y[0] - 0.5;
}

/* Runs the problem from y0 = start to t_end in 1 ms advances, the fast
 * mode split off with the slow part started at w0 (split) or not; y at
 * t_end (y0, y1, the two quadratures), CVODE's steps, and where the root
 * of y0 - 0.5 stopped an advance first (-1 if none did). */
static void run_fast(const FastProblem *p, double start, int split, double w0, double rtol, double t_end, double y[4],
                     long *steps, double *t_root)
{
    SolverProblem prob = {2, 2, 1, fast_rhs, fast_jacobian, fast_quad_rates, fast_roots, (void *)p, fast_lambda};
    char msg[256];
    Solver *s = solver_create(&prob, msg, sizeof msg);
    CHECK(s != NULL);
    const double y0[4] = {start, 0.0, 0.0, 0.0}, scale[4] = {1.0, 1.0, 1.0, 1.0};
    const SolverFastMode fast = {0, start - w0};
    CHECK(solver_restart(s, 0.0, y0, scale, rtol, &DEFAULTS, 1, split ? &fast : NULL, msg, sizeof msg) == 0);
    memcpy(y, y0, sizeof y0);
    *t_root = -1.0;
    for (int k = 1; k <= (int)lround(t_end / 1e-3); ++k) {
        const double t = 1e-3 * k;
        double reached = 0.0;
        int root = -1;
        do {
            CHECK(solver_advance(s, t, t + 1.0, y, &reached, &root, msg, sizeof msg) == 0);
            if (root == 0 && *t_root < 0.0) *t_root = reached;
        } while (reached < t);
    }
    *steps = solver_stats(s).steps;
    solver_free(s);
}

static void a_split_fast_mode_follows_its_closed_form(void)
{
    /* constant lambda: y0 = C exp(-L t) + a sin(w t) + b cos(w t) */
    const FastProblem p = {0, 1e4};
    const double L = p.L, w = 5.0, T = 0.05, D = L * L + w * w;
    const double a = L * L / D, b = -L * w / D, C = 1.0 - b, E = exp(-L * T);
    const double S = sin(w * T), Co = cos(w * T);
    const double I_s = (w - E * (L * S + w * Co)) / D, I_c = (L + E * (w * S - L * Co)) / D;
    const double y0 = C * E + a * S + b * Co;
    const double int_y = C * (1.0 - E) / L + a * (1.0 - Co) / w + b * S / w;
    const double int_y2 = C * C * (1.0 - E * E) / (2.0 * L) + 2.0 * C * (a * I_s + b * I_c) +
                          a * a * (T / 2.0 - sin(2.0 * w * T) / (4.0 * w)) +
                          b * b * (T / 2.0 + sin(2.0 * w * T) / (4.0 * w)) + a * b * S * S / w;
    double split[4], whole[4], t_root;
    long split_steps, whole_steps;
    run_fast(&p, 1.0, 1, b, 1e-10, T, split, &split_steps, &t_root);
    run_fast(&p, 1.0, 0, 0.0, 1e-10, T, whole, &whole_steps, &t_root);
    const double exact[3] = {y0, int_y, int_y2};
    const double got[2][3] = {{split[0], split[2], split[3]}, {whole[0], whole[2], whole[3]}};
    for (int r = 0; r < 2; ++r)
        for (int i = 0; i < 3; ++i) CHECK_CLOSE(got[r][i], exact[i], 1e-9, 1e-13);
    CHECK_CLOSE(split[1], whole[1], 1e-9, 1e-12); /* the slow state is untouched */
    /* CVODE follows only the slow part: a fifth of the steps at most */
    CHECK(split_steps * 5 < whole_steps); /* 37 against 341 */
}

static void a_split_fast_mode_with_a_moving_rate_matches_the_whole_solve(void)
{
    /* lambda = L (1 + 0.2 t): phi moves 1e-3 off L t in the first ms, and
     * exp(-phi) with it; the reference is CVODE on the whole state at 1e-12 */
    const FastProblem p = {1, 1e4};
    double split[4], whole[4], t_root;
    long split_steps, whole_steps;
    run_fast(&p, 1.0, 1, 0.5, 1e-10, 0.02, split, &split_steps, &t_root);
    run_fast(&p, 1.0, 0, 0.0, 1e-12, 0.02, whole, &whole_steps, &t_root);
    for (int i = 0; i < 4; ++i) CHECK_CLOSE(split[i], whole[i], 1e-9, 1e-13);
    /* a smaller transient: the slow part started at 0.9, the share 0.1 */
    run_fast(&p, 1.0, 1, 0.9, 1e-10, 0.02, split, &split_steps, &t_root);
    for (int i = 0; i < 4; ++i) CHECK_CLOSE(split[i], whole[i], 1e-9, 1e-13);
}

static void the_roots_see_the_fast_mode(void)
{
    /* from y0 = 0 the state rises to its slow solution, about 1, within a
     * few 1 / L: it crosses 0.5 at phi = ln 2, in the transient the split
     * carries while CVODE's slow part stays near 1 throughout */
    const FastProblem p = {1, 1e4};
    double y[4], t_split, t_whole;
    long steps;
    run_fast(&p, 0.0, 1, 1.0, 1e-10, 0.002, y, &steps, &t_split);
    run_fast(&p, 0.0, 0, 0.0, 1e-12, 0.002, y, &steps, &t_whole);
    CHECK(t_whole > 0.5 * log(2.0) / p.L && t_whole < 2.0 * log(2.0) / p.L);
    CHECK_CLOSE(t_split, t_whole, 1e-8, 1e-12);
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
        CASE(a_split_fast_mode_follows_its_closed_form),
        CASE(a_split_fast_mode_with_a_moving_rate_matches_the_whole_solve),
        CASE(the_roots_see_the_fast_mode),
    };
    return run_cases("cvode_driver", CASES, N_CASES(CASES), argc, argv);
}
