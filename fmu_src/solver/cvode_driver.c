/* The CVODE driver (solver.h): BDF with Newton iterations, a dense direct
 * linear solver and the problem's analytic Jacobian.  CVODE carries the
 * solved states; the quadratures, which do not feed back, are integrated
 * alongside by the driver, on CVODE's own interpolating polynomial
 * (CVodeGetDky) over every internal CVODE step: a step that spans many
 * communication points has its rates interpolated at 8 Chebyshev points and
 * integrated exactly, so that each point inside it costs a few sums; a
 * shorter step takes the two-point Gauss rule on each piece.  That keeps
 * them as accurate as the states while the implicit solve stays as small as
 * the solved block. */
#include "solver.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_dense.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "text.h"

#if SUNDIALS_VERSION_MAJOR < 6 || SUNDIALS_VERSION_MAJOR > 7
#error "the CVODE driver is written for SUNDIALS 6 and 7"
#endif

/* The interpolating polynomial of CVODE's last internal step (BDF orders
 * up to 5): y(t) = sum_k coef[k] (t - t_end)^k on [t_lo, t_hi]. */
#define SOLVER_MAX_ORDER 5
typedef struct {
    double coef[SOLVER_MAX_ORDER + 1][SOLVER_MAX_STATES];
    double t_end, t_lo, t_hi;
    int order, valid;
} Polynomial;

/* The quadratures' rates over CVODE's last internal step as one Chebyshev
 * interpolant each, integrated once (quad_fit): their antiderivatives as
 * polynomials in x = (t - mid) / half on the step, G(x) = sum_k P[k] x^k,
 * so that the quadratures gained over any part of the step are
 * half (G(x1) - G(x0)).  Fitted at the first request after each internal
 * step; each communication point inside the step then costs one Horner
 * evaluation per quadrature, since a piece starts where the last one ended
 * (G there is kept). */
#define QUAD_NODES 8
typedef struct {
    double P[QUAD_NODES + 1][SOLVER_MAX_STATES];
    double mid, half;
    double x_last, G_last[SOLVER_MAX_STATES]; /* G at the end of the last piece */
    int valid;    /* fitted on the current polynomial */
    int has_last; /* x_last and G_last hold */
} QuadFit;

/* The fast mode split off at the last restart (SolverFastMode), over
 * panels laid out in units of its time constant at the restart: phi at
 * each edge (Simpson's rule on the rate, which moves on the slow time
 * scale), the rate there, and how many panels the state and the
 * quadratures need it for (past them it is below their tolerances). */
#define FAST_PANELS 13
static const double FAST_EDGES[FAST_PANELS + 1] = {0.0, 1.5, 3.0, 4.5, 6.0, 9.0, 12.0, 16.0,
                                                    20.0, 26.0, 32.0, 40.0, 50.0, 60.0};
typedef struct {
    int on, index;
    double amplitude;
    int n_state, n_quad; /* panels in which it counts in the state, in the quadratures */
    double t_edge[FAST_PANELS + 1], phi_edge[FAST_PANELS + 1], rate_edge[FAST_PANELS + 1];
} FastMode;

struct Solver {
    SolverProblem problem;
    SUNContext ctx;
    void *cvode;
    N_Vector y, abstol; /* the solved states */
    N_Vector ydky;      /* scratch for CVODE's derivatives */
    Polynomial poly;    /* over CVODE's last internal step */
    QuadFit quad_fit;   /* the quadratures' rates over the same step */
    FastMode fast;      /* split off at the last restart */
    double quad_tol[SOLVER_MAX_STATES]; /* rtol * scale of each quadrature */
    SUNMatrix A;
    SUNLinearSolver LS;
    double t_solver; /* where CVODE's last internal step ended (it may lie past t_out) */
    double t_out;      /* where the state handed out last lies (quadratures integrated up to it) */
    double t_returned; /* the time CVODE returned last (a root can lie before t_solver) */
    /* a root CVODE found past the last t_end, reported by the advance that reaches it */
    int pending_root;
    double t_pending_root;
    long max_steps;  /* internal steps allowed within one advance */
    int roots_on;    /* the root functions are watched */
    long restarts;
    SolverStats base;  /* counters accumulated before the last CVodeReInit */
    SolverStats cvode_stats; /* CVODE's own since then, as of its last call */
    int stats_cleared; /* counting starts again at the next restart */
    char message[512]; /* the last message CVODE reported */
};

static void refresh_stats(Solver *s);

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data)
{
    const Solver *s = user_data;
    double *yd = N_VGetArrayPointer(ydot);
    if (s->problem.rhs((double)t, N_VGetArrayPointer(y), yd, s->problem.user) != 0) return 1;
    for (int i = 0; i < s->problem.n_solved; ++i)
        if (!isfinite(yd[i])) return 1; /* recoverable: retry smaller */
    return 0;
}

static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user_data, N_Vector t1,
                    N_Vector t2, N_Vector t3)
{
    (void)fy, (void)t1, (void)t2, (void)t3;
    const Solver *s = user_data;
    const int n = s->problem.n_solved;
    double jac[SOLVER_MAX_STATES * SOLVER_MAX_STATES];
    s->problem.jacobian((double)t, N_VGetArrayPointer(y), jac, s->problem.user);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) SM_ELEMENT_D(J, i, j) = jac[i * n + j];
    return 0;
}

static double fast_share(const Solver *s, double t);

static int root_functions(sunrealtype t, N_Vector y, sunrealtype *g, void *user_data)
{
    const Solver *s = user_data;
    double gv[SOLVER_MAX_ROOTS], whole[SOLVER_MAX_STATES];
    const double *yv = N_VGetArrayPointer(y);
    if (s->fast.on) { /* the roots are of the whole state */
        memcpy(whole, yv, sizeof(double) * (size_t)s->problem.n_solved);
        whole[s->fast.index] += fast_share(s, (double)t);
        yv = whole;
    }
    s->problem.roots((double)t, yv, gv, s->problem.user);
    for (int i = 0; i < s->problem.n_roots; ++i) g[i] = gv[i];
    return 0;
}

/* CVODE's messages go to the driver, never to stderr: the instance decides
 * what reaches the user. */
#if SUNDIALS_VERSION_MAJOR >= 7
static void error_handler(int line, const char *function, const char *file, const char *text, SUNErrCode code,
                          void *user_data, SUNContext ctx)
{
    (void)line, (void)file, (void)ctx;
    Solver *s = user_data;
    snprintf(s->message, sizeof s->message, "CVODE %s (code %d): %s", function, (int)code, text);
}
#else
static void error_handler(int code, const char *module, const char *function, char *text, void *user_data)
{
    Solver *s = user_data;
    snprintf(s->message, sizeof s->message, "%s %s (code %d): %s", module, function, code, text);
}
#endif

static int fail(char *msg, size_t msg_len, const char *what, int flag)
{
    snprintf(msg, msg_len, "CVODE set-up failed in %s (flag %d)", what, flag);
    return -1;
}

Solver *solver_create(const SolverProblem *problem, char *msg, size_t msg_len)
{
    if (problem->n_solved < 1 || problem->n_solved + problem->n_quad > SOLVER_MAX_STATES ||
        problem->n_roots > SOLVER_MAX_ROOTS) {
        fail(msg, msg_len, "solver_create (problem size)", -1);
        return NULL;
    }
    Solver *s = calloc(1, sizeof *s);
    if (!s) {
        fail(msg, msg_len, "allocation", -1);
        return NULL;
    }
    s->problem = *problem;
#if SUNDIALS_VERSION_MAJOR >= 7
    const int ctx_flag = SUNContext_Create(SUN_COMM_NULL, &s->ctx);
#else
    const int ctx_flag = SUNContext_Create(NULL, &s->ctx);
#endif
    if (ctx_flag != 0) {
        fail(msg, msg_len, "SUNContext_Create", ctx_flag);
        solver_free(s);
        return NULL;
    }
    const int n = problem->n_solved;
    s->y = N_VNew_Serial(n, s->ctx);
    s->abstol = N_VNew_Serial(n, s->ctx);
    s->ydky = N_VNew_Serial(n, s->ctx);
    /* fused vector operations (CVODE clones y): for a few states the cost is
     * in the calls, not the arithmetic */
    int flag = s->y ? N_VEnableFusedOps_Serial(s->y, SUNTRUE) : -1;
    s->A = SUNDenseMatrix(n, n, s->ctx);
    s->cvode = CVodeCreate(CV_BDF, s->ctx);
    if (flag != 0 || !s->y || !s->abstol || !s->ydky || !s->A || !s->cvode) {
        fail(msg, msg_len, "allocation", flag);
        solver_free(s);
        return NULL;
    }
    s->LS = SUNLinSol_Dense(s->y, s->A, s->ctx);
    if (!s->LS) {
        fail(msg, msg_len, "SUNLinSol_Dense", -1);
        solver_free(s);
        return NULL;
    }
    /* CVODE's memory allocated here, once: every (re)start is then a
     * CVodeReInit, which allocates nothing, so that no step of a real-time
     * loop calls malloc (the first step cost 27,000 instructions more when
     * it made the first CVodeInit) */
    N_VConst(0.0, s->y);
    if ((flag = CVodeInit(s->cvode, rhs, 0.0, s->y)) != CV_SUCCESS || (flag = CVodeSetUserData(s->cvode, s)) != CV_SUCCESS ||
        (flag = CVodeSetLinearSolver(s->cvode, s->LS, s->A)) != CV_SUCCESS ||
        (flag = CVodeSetJacFn(s->cvode, jacobian)) != CV_SUCCESS) {
        fail(msg, msg_len, "CVodeInit and its linear solver", flag);
        solver_free(s);
        return NULL;
    }
#if SUNDIALS_VERSION_MAJOR >= 7
    SUNContext_ClearErrHandlers(s->ctx);
    flag = SUNContext_PushErrHandler(s->ctx, error_handler, s);
#else
    flag = CVodeSetErrHandlerFn(s->cvode, error_handler, s);
#endif
    if (flag != 0) {
        fail(msg, msg_len, "the error handler", flag);
        solver_free(s);
        return NULL;
    }
    return s;
}

void solver_free(Solver *s)
{
    if (!s) return;
    if (s->cvode) CVodeFree(&s->cvode);
    if (s->LS) SUNLinSolFree(s->LS);
    if (s->A) SUNMatDestroy(s->A);
    if (s->abstol) N_VDestroy(s->abstol);
    if (s->y) N_VDestroy(s->y);
    if (s->ydky) N_VDestroy(s->ydky);
    if (s->ctx) SUNContext_Free(&s->ctx);
    free(s);
}


void solver_shape(const Solver *s, int *n_solved, int *n_quad)
{
    *n_solved = s->problem.n_solved;
    *n_quad = s->problem.n_quad;
}

/* phi over [t_a, t] within one panel, from the rate at t_a: Simpson's rule.
 * The rate moves on the slow time scale (the caller splits only where it
 * changes by less than a percent over the whole transient), so that its
 * error, (t - t_a)^5 |rate''''| / 2880, is below 1e-16 of phi. */
static double fast_phi_over(const Solver *s, double t_a, double rate_a, double t)
{
    const double h = t - t_a;
    const double mid = s->problem.fast_rate(t_a + 0.5 * h, s->problem.user), end = s->problem.fast_rate(t, s->problem.user);
    return h / 6.0 * (rate_a + 4.0 * mid + end);
}

/* The fast mode's share of its state at t inside panel j: amplitude
 * exp(-phi(t)), phi from the panel's edge. */
static double share_in_panel(const Solver *s, int j, double t)
{
    const FastMode *f = &s->fast;
    return f->amplitude * exp(-(f->phi_edge[j] + fast_phi_over(s, f->t_edge[j], f->rate_edge[j], t)));
}

/* The fast mode's share of its state at t: inside its panels, 0 past
 * them (below a millionth of the state's absolute tolerance there). */
static double fast_share(const Solver *s, double t)
{
    const FastMode *f = &s->fast;
    if (!f->on || !(t >= f->t_edge[0] && t <= f->t_edge[f->n_state])) return 0.0;
    int j = 0;
    while (j + 1 < f->n_state && t > f->t_edge[j + 1]) ++j;
    return share_in_panel(s, j, t);
}

/* The first of the panels' edges at or past phi = s_needed (all of them
 * for a larger one, none for s_needed <= 0). */
static int panels_to(double s_needed)
{
    int j = 0;
    while (j < FAST_PANELS && FAST_EDGES[j] < s_needed) ++j;
    return j;
}

/* Splits the fast mode off at a restart at t (SolverFastMode): keeps it
 * where it is above a millionth of its state's absolute tolerance, lays
 * out its panels, and finds how far the quadratures need its share.  The
 * energies' rates are at most quadratic in the state, so that the share's
 * effect on them, a T + b T^2 with T the share, is bounded by the larger of
 * its values at T and -T at the start, and decays at least as exp(-phi):
 * its integral past phi is below that bound times exp(-phi) / rate (1.5
 * for the rate's slow change).  The quadratures take the share until that
 * is a thousandth of their tolerance. */
static void fast_setup(Solver *s, double t, const double *y, const double *abstol, const SolverFastMode *fast)
{
    FastMode *f = &s->fast;
    f->on = 0;
    if (!fast || !s->problem.fast_rate || fast->index < 0 || fast->index >= s->problem.n_solved) return;
    const double A = fast->amplitude, rate = s->problem.fast_rate(t, s->problem.user);
    if (!(isfinite(A) && isfinite(rate) && rate > 0.0)) return;
    f->n_state = panels_to(log(fabs(A) / (1e-6 * abstol[fast->index])));
    if (f->n_state == 0) return;
    f->index = fast->index;
    f->amplitude = A;
    f->t_edge[0] = t;
    f->phi_edge[0] = 0.0;
    f->rate_edge[0] = rate;
    for (int j = 1; j <= f->n_state; ++j) {
        f->t_edge[j] = t + FAST_EDGES[j] / rate;
        f->phi_edge[j] = f->phi_edge[j - 1] + fast_phi_over(s, f->t_edge[j - 1], f->rate_edge[j - 1], f->t_edge[j]);
        f->rate_edge[j] = s->problem.fast_rate(f->t_edge[j], s->problem.user);
    }
    f->n_quad = 0;
    const int n = s->problem.n_solved, nq = s->problem.n_quad;
    if (nq > 0) {
        /* the rates at the slow part w, at w + A (the state itself) and at w - A */
        double y_slow[SOLVER_MAX_STATES], y_minus[SOLVER_MAX_STATES];
        double r_slow[SOLVER_MAX_STATES], r_plus[SOLVER_MAX_STATES], r_minus[SOLVER_MAX_STATES];
        memcpy(y_slow, y, sizeof(double) * (size_t)n);
        y_slow[f->index] -= A;
        memcpy(y_minus, y_slow, sizeof(double) * (size_t)n);
        y_minus[f->index] -= A;
        s->problem.quad_rates(t, y_slow, r_slow, s->problem.user);
        s->problem.quad_rates(t, y, r_plus, s->problem.user);
        s->problem.quad_rates(t, y_minus, r_minus, s->problem.user);
        double s_quad = 0.0;
        for (int i = 0; i < nq; ++i) {
            const double bound = fmax(fabs(r_plus[i] - r_slow[i]), fabs(r_minus[i] - r_slow[i]));
            const double tol = 1e-3 * s->quad_tol[i];
            const double need = bound > 0.0 ? log(1.5 * bound / (rate * tol)) : 0.0;
            s_quad = fmax(s_quad, isfinite(need) ? need : FAST_EDGES[FAST_PANELS]);
        }
        f->n_quad = panels_to(s_quad);
        if (f->n_quad > f->n_state) f->n_quad = f->n_state;
    }
    f->on = 1;
}

int solver_restart(Solver *s, double t, const double *y, const double *scale, double rtol,
                   const SolverLimits *lim, int use_roots, const SolverFastMode *fast, char *msg, size_t msg_len)
{
    const int n = s->problem.n_solved;
    double *yv = N_VGetArrayPointer(s->y), *av = N_VGetArrayPointer(s->abstol);
    for (int i = 0; i < n; ++i) {
        yv[i] = y[i];
        av[i] = rtol * scale[i];
    }
    for (int i = 0; i < s->problem.n_quad; ++i) s->quad_tol[i] = rtol * scale[n + i];
    fast_setup(s, t, y, av, fast);
    if (s->fast.on) yv[s->fast.index] -= s->fast.amplitude; /* CVODE integrates the slow part */
    s->t_solver = s->t_out = s->t_returned = t;
    s->poly.valid = 0;
    s->quad_fit.valid = 0;
    s->pending_root = -1;
    s->max_steps = lim->max_steps; /* enforced by solver_advance: CVODE takes one step per call there */
    /* CVodeReInit zeroes CVODE's counters: keep the totals */
    const SolverStats st = solver_stats(s);
    s->base = s->stats_cleared ? (SolverStats){0, 0, 0, 0} : (SolverStats){st.steps, st.rhs_evals, st.jac_evals, 0};
    int flag;
    if ((flag = CVodeReInit(s->cvode, t, s->y)) != CV_SUCCESS) return fail(msg, msg_len, "CVodeReInit", flag);
    s->cvode_stats = (SolverStats){0, 0, 0, 0};
    s->stats_cleared = 0;
    s->restarts++;
    const int want_roots = use_roots && s->problem.n_roots > 0;
    if (want_roots || s->roots_on) {
        if ((flag = CVodeRootInit(s->cvode, want_roots ? s->problem.n_roots : 0, want_roots ? root_functions : NULL)) !=
            CV_SUCCESS)
            return fail(msg, msg_len, "CVodeRootInit", flag);
        if (want_roots && (flag = CVodeSetNoInactiveRootWarn(s->cvode)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeSetNoInactiveRootWarn", flag);
        s->roots_on = want_roots;
    }
    if ((flag = CVodeSVtolerances(s->cvode, rtol, s->abstol)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSVtolerances", flag);
    if ((flag = CVodeSetMaxOrd(s->cvode, lim->max_order)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxOrd", flag);
    if ((flag = CVodeSetMaxStep(s->cvode, lim->h_max)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxStep", flag);
    if ((flag = CVodeSetMaxErrTestFails(s->cvode, lim->max_err_test_fails)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxErrTestFails", flag);
    if ((flag = CVodeSetMaxConvFails(s->cvode, lim->max_conv_fails)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxConvFails", flag);
    if ((flag = CVodeSetMaxHnilWarns(s->cvode, -1)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxHnilWarns", flag);
    return 0;
}

/* CVODE's interpolating polynomial over its last internal step, in
 * Taylor form about the step's end: read once per internal step through
 * CVodeGetDky (its derivatives at tn), then evaluated here by Horner's rule
 * for every point inside the step (the interpolated state at each t_end and
 * the quadrature nodes), instead of one CVodeGetDky per point. */
static int capture_polynomial(Solver *s)
{
    Polynomial *p = &s->poly;
    sunrealtype tn = 0.0, hu = 0.0;
    int q = 0;
    if (CVodeGetCurrentTime(s->cvode, &tn) != CV_SUCCESS || CVodeGetLastStep(s->cvode, &hu) != CV_SUCCESS ||
        CVodeGetLastOrder(s->cvode, &q) != CV_SUCCESS || q < 0 || q > SOLVER_MAX_ORDER)
        return -1;
    double inverse_factorial = 1.0;
    for (int k = 0; k <= q; ++k) {
        if (k > 0) inverse_factorial /= (double)k;
        if (CVodeGetDky(s->cvode, tn, k, s->ydky) != CV_SUCCESS) return -1;
        const double *d = N_VGetArrayPointer(s->ydky);
        for (int i = 0; i < s->problem.n_solved; ++i) p->coef[k][i] = d[i] * inverse_factorial;
    }
    p->order = q;
    p->t_end = (double)tn;
    /* CVodeGetDky's own slack at the ends of the step */
    const double fuzz = 100.0 * DBL_EPSILON * (fabs((double)tn) + fabs((double)hu));
    p->t_lo = (double)tn - fabs((double)hu) - fuzz;
    p->t_hi = (double)tn + fuzz;
    p->valid = 1;
    s->quad_fit.valid = 0;
    return 0;
}

/* The solved states at t within the last internal step, into y. */
static int interpolate(const Solver *s, double t, double *y)
{
    const Polynomial *p = &s->poly;
    if (!p->valid || !(t >= p->t_lo && t <= p->t_hi)) return -1;
    const double dt = t - p->t_end;
    for (int i = 0; i < s->problem.n_solved; ++i) {
        double v = p->coef[p->order][i];
        for (int k = p->order - 1; k >= 0; --k) v = v * dt + p->coef[k][i];
        y[i] = v;
    }
    return 0;
}

/* Chebyshev points of the first kind on [-1, 1], cos(pi (j + 1/2) / 8):
 * the interpolant through them is exact for rates of degree 7 in t over
 * the step, which is smooth on the step's scale (CVODE sized the step so
 * that the states' polynomial of order <= 5 holds to the tolerance), and
 * its error for smooth rates is near the best polynomial's. */
static const double QUAD_X[QUAD_NODES] = {0.9807852804032304,  0.8314696123025452,  0.5555702330196023,
                                          0.19509032201612833, -0.19509032201612833, -0.5555702330196023,
                                          -0.8314696123025452, -0.9807852804032304};

/* T_0(x) .. T_QUAD_NODES(x) by the three-term recurrence. */
static void chebyshev_values(double x, double T[QUAD_NODES + 1])
{
    T[0] = 1.0;
    T[1] = x;
    for (int k = 1; k < QUAD_NODES; ++k) T[k + 1] = 2.0 * x * T[k] - T[k - 1];
}

/* The quadratures' rates at the Chebyshev points of CVODE's last internal
 * step, their interpolants' coefficients a_k = (2 / N) sum_j r_j T_k(x_j)
 * (the series a_0 / 2 + sum a_k T_k), the antiderivatives' Chebyshev
 * coefficients B_k = (a_{k-1} - a_{k+1}) / (2k) (from int T_0 = T_1,
 * int T_1 = T_2 / 4, int T_k = T_{k+1} / (2 (k+1)) - T_{k-1} / (2 (k-1));
 * the constant cancels in every difference), and those in powers of x
 * (T_{k+1} = 2 x T_k - T_{k-1}; on [-1, 1] with degree 8 the powers'
 * coefficients stay within 2^7 of the series'). */
static int quad_fit(Solver *s)
{
    QuadFit *f = &s->quad_fit;
    const Polynomial *p = &s->poly;
    const int nq = s->problem.n_quad;
    f->mid = 0.5 * (p->t_lo + p->t_hi);
    f->half = 0.5 * (p->t_hi - p->t_lo);
    double a[QUAD_NODES + 2][SOLVER_MAX_STATES] = {{0.0}};
    for (int j = 0; j < QUAD_NODES; ++j) {
        const double t = f->mid + f->half * QUAD_X[j];
        double y[SOLVER_MAX_STATES], r[SOLVER_MAX_STATES], T[QUAD_NODES + 1];
        if (interpolate(s, t, y) != 0) return -1;
        s->problem.quad_rates(t, y, r, s->problem.user);
        chebyshev_values(QUAD_X[j], T);
        for (int k = 0; k < QUAD_NODES; ++k)
            for (int i = 0; i < nq; ++i) a[k][i] += T[k] * r[i];
    }
    /* the powers of x in T_0 .. T_N, row k the coefficients of T_k */
    double c[QUAD_NODES + 1][QUAD_NODES + 1] = {{0.0}};
    c[0][0] = 1.0;
    c[1][1] = 1.0;
    for (int k = 1; k < QUAD_NODES; ++k)
        for (int m = 0; m <= k + 1; ++m) c[k + 1][m] = (m > 0 ? 2.0 * c[k][m - 1] : 0.0) - c[k - 1][m];
    for (int m = 0; m <= QUAD_NODES; ++m)
        for (int i = 0; i < nq; ++i) f->P[m][i] = 0.0;
    for (int k = 1; k <= QUAD_NODES; ++k)
        for (int i = 0; i < nq; ++i) {
            const double B = (a[k - 1][i] - a[k + 1][i]) * (1.0 / QUAD_NODES) / k; /* (2/N) (a' - a'') / (2k) */
            for (int m = 0; m <= k; ++m) f->P[m][i] += B * c[k][m];
        }
    f->valid = 1;
    f->has_last = 0;
    return 0;
}

/* G(x) of every quadrature (QuadFit), by Horner's rule. */
static void quad_antiderivative(const QuadFit *f, int nq, double x, double *G)
{
    for (int i = 0; i < nq; ++i) {
        double v = f->P[QUAD_NODES][i];
        for (int m = QUAD_NODES - 1; m >= 0; --m) v = v * x + f->P[m][i];
        G[i] = v;
    }
}

/* Gauss-Legendre nodes on [-1, 1], 2 points (weights 1): exact for degree
 * 3, fourth order in the step, inside the error CVODE allows the states
 * over the same step (the energy balance holds to 1e-8 at tolerance 1e-9). */
static const double GL_X[2] = {-0.5773502691896258, 0.5773502691896258};

/* Adds the quadratures gained over [t0, t1], within CVODE's last internal
 * step, in an advance of length span.  The pieces of a step that spans
 * many communication points share its Chebyshev fit, eight rate
 * evaluations for all of them; a piece takes the two-point Gauss rule, two
 * evaluations, where no fit is made yet and the rest of the step holds
 * fewer than eight more advances as long: the whole step (the many short
 * steps inside one communication step after a restart), its rest, or a
 * step a few communication steps long (the load FMU's). */
static int integrate_slow_quadratures(Solver *s, double t0, double t1, double span, double *q)
{
    const int nq = s->problem.n_quad;
    const Polynomial *p = &s->poly;
    if (!p->valid || !(t0 >= p->t_lo && t1 <= p->t_hi)) return -1;
    if (!s->quad_fit.valid && !(p->t_hi - t1 > 8.0 * span)) {
        const double half = 0.5 * (t1 - t0), mid = 0.5 * (t0 + t1);
        for (int k = 0; k < 2; ++k) {
            const double t = mid + half * GL_X[k];
            double y[SOLVER_MAX_STATES], r[SOLVER_MAX_STATES];
            if (interpolate(s, t, y) != 0) return -1;
            s->problem.quad_rates(t, y, r, s->problem.user);
            for (int i = 0; i < nq; ++i) q[i] += half * r[i];
        }
        return 0;
    }
    if (!s->quad_fit.valid && quad_fit(s) != 0) return -1;
    QuadFit *f = &s->quad_fit;
    if (!(f->half > 0.0)) return 0; /* a step of no length gains nothing */
    const double x0 = (t0 - f->mid) / f->half, x1 = (t1 - f->mid) / f->half;
    double G1[SOLVER_MAX_STATES];
    if (!(f->has_last && f->x_last == x0)) quad_antiderivative(f, nq, x0, f->G_last); /* G at the piece's start */
    quad_antiderivative(f, nq, x1, G1);
    for (int i = 0; i < nq; ++i) {
        q[i] += f->half * (G1[i] - f->G_last[i]);
        f->G_last[i] = G1[i];
    }
    f->x_last = x1;
    f->has_last = 1;
    return 0;
}

/* Gauss-Legendre nodes and weights on [-1, 1], 8 points (half of them:
 * the rule is symmetric), exact for degree 15: on a panel of width W in
 * units of the transient's time constant, its relative error for
 * exp(-2 phi) is about 2e-18 W^17, below 3e-15 on the first panels (W =
 * 1.5) and, weighted by exp(-2 phi) at their start, on the wider ones. */
static const double GL8_X[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
static const double GL8_W[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

/* Adds the fast mode's share of the quadratures over [t0, t1], within
 * CVODE's last internal step: the rates at the whole state less those at
 * its slow part, by the 8-point Gauss rule on each panel's part in it. */
static int integrate_fast_share(Solver *s, double t0, double t1, double *q)
{
    const FastMode *f = &s->fast;
    const int nq = s->problem.n_quad;
    for (int j = 0; j < f->n_quad && f->t_edge[j] < t1; ++j) {
        const double a = fmax(t0, f->t_edge[j]), b = fmin(t1, f->t_edge[j + 1]);
        if (!(b > a)) continue;
        const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
        for (int k = 0; k < 8; ++k) {
            const double t = mid + (k < 4 ? -half : half) * GL8_X[k % 4];
            const double weight = half * GL8_W[k % 4];
            double y[SOLVER_MAX_STATES], r_slow[SOLVER_MAX_STATES], r_whole[SOLVER_MAX_STATES];
            if (interpolate(s, t, y) != 0) return -1;
            s->problem.quad_rates(t, y, r_slow, s->problem.user);
            y[f->index] += share_in_panel(s, j, t);
            s->problem.quad_rates(t, y, r_whole, s->problem.user);
            for (int i = 0; i < nq; ++i) q[i] += weight * (r_whole[i] - r_slow[i]);
        }
    }
    return 0;
}

/* The quadratures over [t0, t1]: the slow part's rates, and the fast
 * mode's share where it counts. */
static int integrate_quadratures(Solver *s, double t0, double t1, double span, double *q)
{
    if (s->problem.n_quad == 0) return 0;
    if (integrate_slow_quadratures(s, t0, t1, span, q) != 0) return -1;
    if (s->fast.on && s->fast.n_quad > 0 && t0 < s->fast.t_edge[s->fast.n_quad]) return integrate_fast_share(s, t0, t1, q);
    return 0;
}

/* The outcome of one internal step (internal_step). */
enum { STEP_TAKEN = 0, STEP_FAILED = -1, STEP_LOST_POLYNOMIAL = -2 };

/* One internal step of CVODE towards t_end (CV_ONE_STEP, the stop time set
 * by the caller), the steps of the advance counted against max_steps: the
 * step's end in *t_ret and CVODE's flag in *flag, the solver's times and its
 * polynomial brought up to date.  STEP_TAKEN, STEP_FAILED with the message,
 * or STEP_LOST_POLYNOMIAL. */
static int internal_step(Solver *s, double t_end, long *steps, double *t_ret, int *flag, char *msg, size_t msg_len)
{
    if (++*steps > s->max_steps) {
        snprintf(msg, msg_len,
                 "the solver failed: it needed more than solver.max_steps = %ld internal steps, stopped at t = %s s",
                 s->max_steps, TXT_NUM(s->t_returned));
        return STEP_FAILED;
    }
    sunrealtype t_cvode = s->t_returned;
    *flag = CVode(s->cvode, t_end, s->y, &t_cvode, CV_ONE_STEP);
    refresh_stats(s);
    if (*flag < 0) {
        snprintf(msg, msg_len, "the solver failed at t = %s s (flag %d): %s", TXT_NUM((double)t_cvode), *flag,
                 s->message[0] ? s->message : "no message");
        return STEP_FAILED;
    }
    if (!((double)t_cvode > s->t_returned)) {
        /* a step that does not move the time (t + h == t) would be repeated
         * until max_steps: end the advance at once instead */
        sunrealtype h_last = 0.0;
        CVodeGetLastStep(s->cvode, &h_last);
        snprintf(msg, msg_len,
                 "the solver made no progress at t = %s s: its internal step h = %s s no longer advances the time "
                 "(t + h == t)",
                 TXT_NUM(s->t_returned), TXT_NUM((double)h_last));
        return STEP_FAILED;
    }
    sunrealtype t_current = t_cvode;
    CVodeGetCurrentTime(s->cvode, &t_current);
    *t_ret = (double)t_cvode;
    s->t_returned = *t_ret;
    const double t_was = s->t_solver;
    s->t_solver = fmax((double)t_current, *t_ret);
    if (s->t_solver != t_was && capture_polynomial(s) != 0) return STEP_LOST_POLYNOMIAL;
    return STEP_TAKEN;
}

/* A root CVODE returned at t_ret: it ends the advance if it is by t_end,
 * else the advance that reaches it reports it. */
static void take_root(Solver *s, double t_ret, double t_end, double *t_stop, int *root)
{
    int found[SOLVER_MAX_ROOTS] = {0};
    CVodeGetRootInfo(s->cvode, found);
    int first = -1;
    for (int i = 0; i < s->problem.n_roots && first < 0; ++i)
        if (found[i] != 0) first = i;
    if (t_ret <= t_end) {
        *t_stop = t_ret;
        *root = first;
    } else {
        s->pending_root = first;
        s->t_pending_root = t_ret;
    }
}

int solver_advance(Solver *s, double t_end, double horizon, double *y, double *t_reached, int *root, char *msg,
                   size_t msg_len)
{
    const int n = s->problem.n_solved, nq = s->problem.n_quad;
    s->message[0] = '\0';
    *root = -1;
    double q[SOLVER_MAX_STATES];
    for (int i = 0; i < nq; ++i) q[i] = y[n + i];
    /* the quadratures stand at t_out; the advance ends at t_end, or at a
     * root that CVODE found past an earlier t_end */
    double t_prev = s->t_out, t_stop = t_end;
    const double span = t_end - s->t_out; /* the length of this advance */
    if (s->pending_root >= 0 && s->t_pending_root <= t_end) {
        t_stop = s->t_pending_root;
        *root = s->pending_root;
        s->pending_root = -1;
    }
    int landed = 0; /* the last internal step ended at t_stop itself */
    if (s->t_solver < t_stop) {
        /* the rest of CVODE's last step first, on its polynomial, unless a
         * root returned inside that step leaves CVODE more of it to search */
        if (s->t_returned >= s->t_solver && s->t_solver > t_prev) {
            if (integrate_quadratures(s, t_prev, s->t_solver, span, q) != 0) goto interpolation_failed;
            t_prev = s->t_solver;
        }
        int flag = CVodeSetStopTime(s->cvode, fmax(horizon, t_end));
        if (flag != CV_SUCCESS) return fail(msg, msg_len, "CVodeSetStopTime", flag);
        /* one internal step at a time, to integrate the quadratures over
         * each: CVODE may step past t_end up to the horizon (where the
         * caller knows the inputs' trajectory holds), and with horizon <=
         * t_end the stop time makes the last step land on t_end exactly */
        long steps = 0;
        do {
            double t_ret;
            const int taken = internal_step(s, t_end, &steps, &t_ret, &flag, msg, msg_len);
            if (taken == STEP_FAILED) return -1;
            if (taken == STEP_LOST_POLYNOMIAL) goto interpolation_failed;
            if (flag == CV_ROOT_RETURN) take_root(s, t_ret, t_end, &t_stop, root);
            const double upto = fmin(t_ret, t_stop);
            if (upto > t_prev && integrate_quadratures(s, t_prev, upto, span, q) != 0) goto interpolation_failed;
            t_prev = fmax(t_prev, upto);
            landed = flag != CV_ROOT_RETURN && t_ret == t_stop && s->t_solver == t_stop;
        } while (t_prev < t_stop && flag != CV_ROOT_RETURN);
    } else if (t_stop > t_prev) {
        /* CVODE has already stepped past: the quadratures on its polynomial */
        if (integrate_quadratures(s, t_prev, t_stop, span, q) != 0) goto interpolation_failed;
    }
    if (landed) {
        const double *yv = N_VGetArrayPointer(s->y); /* CVODE's own state there */
        for (int i = 0; i < n; ++i) y[i] = yv[i];
    } else if (interpolate(s, t_stop, y) != 0) {
        goto interpolation_failed;
    }
    if (s->fast.on) y[s->fast.index] += fast_share(s, t_stop); /* the whole state */
    s->t_out = t_stop;
    *t_reached = t_stop;
    for (int i = 0; i < nq; ++i) y[n + i] = q[i];
    return 0;
interpolation_failed:
    snprintf(msg, msg_len, "the solver's interpolation failed at t = %s s", TXT_NUM(t_prev));
    return -1;
}

double solver_time(const Solver *s) { return s->t_solver; }

double solver_next_step(const Solver *s)
{
    sunrealtype h = 0.0;
    if (CVodeGetCurrentStep(s->cvode, &h) != CV_SUCCESS) return 0.0;
    return fabs((double)h);
}

void solver_set_step_budget(Solver *s, long max_steps) { s->max_steps = max_steps; }

SolverTrace solver_trace(const Solver *s)
{
    SolverTrace tr = {0.0, 0, 0, 0};
    sunrealtype h = 0.0;
    long nef = 0, ncf = 0;
    if (CVodeGetLastStep(s->cvode, &h) == CV_SUCCESS) tr.last_h = (double)h;
    CVodeGetLastOrder(s->cvode, &tr.last_order);
    if (CVodeGetNumErrTestFails(s->cvode, &nef) == CV_SUCCESS) tr.err_test_fails = nef;
    if (CVodeGetNumNonlinSolvConvFails(s->cvode, &ncf) == CV_SUCCESS) tr.conv_fails = ncf;
    return tr;
}

void solver_clear_stats(Solver *s)
{
    s->stats_cleared = 1;
    s->restarts = 0;
    s->base = (SolverStats){0, 0, 0, 0};
}

/* CVODE's counters, read back after the advances that called it (a step
 * ending inside an internal step made earlier costs nothing here). */
static void refresh_stats(Solver *s)
{
    SolverStats st = {0, 0, 0, 0};
    CVodeGetNumSteps(s->cvode, &st.steps);
    CVodeGetNumRhsEvals(s->cvode, &st.rhs_evals);
    CVodeGetNumJacEvals(s->cvode, &st.jac_evals);
    s->cvode_stats = st;
}

SolverStats solver_stats(const Solver *s)
{
    if (s->stats_cleared) return (SolverStats){0, 0, 0, 0};
    SolverStats st = s->cvode_stats; /* zero until CVODE has been called */
    st.restarts = s->restarts;
    st.steps += s->base.steps;
    st.rhs_evals += s->base.rhs_evals;
    st.jac_evals += s->base.jac_evals;
    return st;
}

int solver_dense_solve(int n, const double *A, double *b)
{
    /* SUNDIALS' dense routines take the matrix by columns */
    sunrealtype storage[SOLVER_MAX_STATES * SOLVER_MAX_STATES], *columns[SOLVER_MAX_STATES];
    sunindextype pivots[SOLVER_MAX_STATES];
    if (n < 1 || n > SOLVER_MAX_STATES) return -1;
    for (int j = 0; j < n; ++j) {
        columns[j] = storage + (size_t)j * (size_t)n;
        for (int i = 0; i < n; ++i) columns[j][i] = A[(size_t)i * (size_t)n + (size_t)j];
    }
    if (SUNDlsMat_denseGETRF(columns, n, n, pivots) != 0) return -1;
    SUNDlsMat_denseGETRS(columns, n, pivots, b);
    return 0;
}
