/* The solver driver behind a small interface: a problem of n_solved
 * states that CVODE solves implicitly (BDF, dense direct linear solver, the
 * problem's analytic Jacobian) and n_quad quadratures whose rates do not
 * feed back, integrated alongside over each internal step on CVODE's
 * interpolating polynomial (a Chebyshev fit where the step spans several
 * advances, the two-point Gauss rule otherwise); optionally n_roots root
 * functions, so that an advance can stop where one crosses zero.  One
 * SUNContext per driver, so that every instance is independent and nothing
 * is global.  Builds against SUNDIALS 6 and 7. */
#ifndef SOLVER_H
#define SOLVER_H

#include <stddef.h>

#define SOLVER_MAX_STATES 16
#define SOLVER_MAX_ROOTS 8

typedef struct {
    int n_solved, n_quad, n_roots;
    /* d y_solved / dt; nonzero if the rates are not finite (CVODE retries) */
    int (*rhs)(double t, const double *y, double *ydot, void *user);
    /* d ydot_i / d y_j of the solved states, row-major n_solved x n_solved */
    void (*jacobian)(double t, const double *y, double *J, void *user);
    /* the quadratures' rates from the solved states */
    void (*quad_rates)(double t, const double *y, double *rates, void *user);
    /* root functions of the solved states */
    void (*roots)(double t, const double *y, double *g, void *user);
    void *user;
    /* the decay rate lambda(t) > 0 of the problem's fast linear mode
     * (SolverFastMode), or NULL if it has none */
    double (*fast_rate)(double t, void *user);
} SolverProblem;

/* A fast mode split off one solved state at a restart at t0: that state is
 * y_i = w + amplitude exp(-phi(t)), phi(t) = int_t0^t fast_rate, and CVODE
 * integrates w alone.  It holds where the problem's rate of y_i is linear
 * in y_i with the coefficient -fast_rate(t) and no other solved state's
 * rate depends on y_i: w then obeys the same equation as y_i, and a caller
 * that starts w where that equation's slow solution lies (w moves on the
 * slow time scale only) spares CVODE the transient, which the driver adds
 * in closed form to the state it hands out, to the root functions and, by
 * a composite Gauss rule over the transient's own time scale, to the
 * quadratures. */
typedef struct {
    int index;        /* the solved state */
    double amplitude; /* y_i - w at t0 */
} SolverFastMode;

/* The limits of one advance; every one reaches CVODE (max_steps is the
 * driver's own count of CVODE's one-step calls).  h_max first: no padding,
 * so that the instance's table of settings can be checked against it. */
typedef struct {
    double h_max; /* 0 = unlimited */
    int max_steps, max_order, max_err_test_fails, max_conv_fails;
} SolverLimits;

/* The largest counts the instance accepts, and the smallest h_max > 0:
 * with them every advance ends after a bounded amount of work (docs/performance.md, Bounded work). */
#define SOLVER_MAX_STEPS_LIMIT 1000000
#define SOLVER_MAX_FAILS_LIMIT 100
#define SOLVER_H_MAX_FLOOR 0x1p-40

typedef struct {
    long steps, rhs_evals, jac_evals, restarts;
} SolverStats;

typedef struct Solver Solver;

/* Creates the solver of a problem (copied); NULL with msg on failure. */
Solver *solver_create(const SolverProblem *problem, char *msg, size_t msg_len);
void solver_free(Solver *s);
/* The problem's size: solved states and quadratures. */
void solver_shape(const Solver *s, int *n_solved, int *n_quad);
/* (Re)starts the integration at t from y (solved states, then
 * quadratures): the history is discarded, as it must be at a
 * discontinuity.  Absolute tolerances are rtol * scale per state (the
 * quadratures' scales bound what the fast mode may leave out of them); with
 * use_roots the root functions are watched until the next restart.  fast,
 * if not NULL, splits a fast mode off (SolverFastMode; y stays the whole
 * state); the driver keeps it only where it is above the tolerance. */
int solver_restart(Solver *s, double t, const double *y, const double *scale, double rtol,
                   const SolverLimits *lim, int use_roots, const SolverFastMode *fast, char *msg, size_t msg_len);
/* The internal steps the next advances may take, each (the caller's budget
 * of one communication step; solver_restart sets it to lim->max_steps). */
void solver_set_step_budget(Solver *s, long max_steps);
/* Integrates from where the state was handed out last to exactly t_end:
 * y holds the state there on entry (its quadratures are carried on from
 * it) and receives the state at t_end.  With horizon > t_end CVODE may step
 * past t_end, as far as the horizon, and the state at t_end is interpolated
 * on its polynomial (the next advance then often needs no step at all): the
 * caller's promise that the problem's inputs hold up to the horizon, and
 * its duty to restart if they do not continue past t_end.  With horizon <=
 * t_end the last internal step lands on t_end.  Stops earlier, at
 * *t_reached, where a watched root function crosses zero (*root set to its
 * index; a root found past t_end is reported by the advance that reaches
 * it).  Returns 0, or -1 with msg (the solver's own reason); on failure y is
 * not to be used. */
int solver_advance(Solver *s, double t_end, double horizon, double *y, double *t_reached, int *root, char *msg,
                   size_t msg_len);
/* Where CVODE's integration stands (past the last t_end when it stepped
 * beyond), and the size of its next internal step (0 before the first). */
double solver_time(const Solver *s);
double solver_next_step(const Solver *s);
/* What CVODE itself reports of its integration since the last restart, read
 * back through its own getters: the last internal step and its order, and
 * the error-test and nonlinear convergence failures (how the tests show
 * that every limit reached CVODE). */
typedef struct {
    double last_h;
    int last_order;
    long err_test_fails, conv_fails;
} SolverTrace;
SolverTrace solver_trace(const Solver *s);

/* Counters since creation or the last solver_clear_stats; restarts counts
 * every (re)initialisation. */
SolverStats solver_stats(const Solver *s);
void solver_clear_stats(Solver *s);

/* Solves A x = b for x (n <= SOLVER_MAX_STATES) with SUNDIALS' dense LU
 * with partial pivoting: A is row-major and left as it is, b is overwritten
 * by x.  Returns 0, or -1 if A is singular. */
int solver_dense_solve(int n, const double *A, double *b);

#endif
