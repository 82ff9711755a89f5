/* The CVODE driver: BDF with Newton iterations, a dense direct linear solver
 * and the model's analytic Jacobian.  CVODE carries the charge deficit and
 * the two Prony histories; the four energy integrals, which do not feed
 * back, are integrated alongside by the driver: after every internal CVODE
 * step, Gauss-Legendre quadrature of their rates over that step on CVODE's
 * own interpolating polynomial (CVodeGetDky).  That keeps them as accurate
 * as the states while the implicit solve stays 3 x 3 (a step costs about
 * 40 % less than with seven states).  One SUNContext per driver, so that
 * every FMU instance is independent and nothing is global. */
#ifndef CVODE_DRIVER_H
#define CVODE_DRIVER_H

#include <stddef.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "dea_model.h"

typedef struct {
    int max_steps, max_order, max_err_test_fails, max_conv_fails;
    double h_max; /* 0 = unlimited */
} SolverLimits;

typedef struct {
    long steps, rhs_evals, jac_evals, restarts;
} SolverStats;

typedef struct {
    SUNContext ctx;
    void *cvode;
    N_Vector y, abstol; /* the DEA_NODE states CVODE solves */
    N_Vector ydky;      /* scratch for the interpolated states */
    double t_solver;    /* where CVODE's last internal step ended */
    long max_steps;     /* internal steps allowed within one advance */
    SUNMatrix A;
    SUNLinearSolver LS;
    int initialised; /* CVodeInit has been called */
    const DeaModel *model;
    DeaTrajectory traj; /* what the RHS sees during the current advance */
    long restarts;
    SolverStats base; /* counters accumulated before the last CVodeReInit */
    int stats_cleared; /* counting starts again at the next restart */
    char message[512]; /* the last message CVODE reported */
} CvodeDriver;

/* Creates the solver; returns 0, or -1 with msg. */
int cvd_create(CvodeDriver *d, const DeaModel *model, char *msg, size_t msg_len);
void cvd_free(CvodeDriver *d);
/* (Re)starts the integration at t from y: the history is discarded, as it
 * must be at a discontinuity of the inputs.  Absolute tolerances are
 * rtol * scale per state. */
int cvd_restart(CvodeDriver *d, double t, const double y[DEA_NSTATES],
                const double scale[DEA_NSTATES], double rtol, const SolverLimits *lim, char *msg,
                size_t msg_len);
/* Integrates along the trajectory from the current time to exactly t_end
 * (never beyond): y holds the state at the start (its energies are carried
 * on from there) and receives the state at t_end.  Returns 0, or -1 with msg
 * (the solver's own reason); on failure y is not to be used. */
int cvd_advance(CvodeDriver *d, const DeaTrajectory *tr, double t_end, double y[DEA_NSTATES],
                char *msg, size_t msg_len);
/* Counters since creation or the last cvd_clear_stats; restarts counts
 * every (re)initialisation. */
SolverStats cvd_stats(const CvodeDriver *d);
void cvd_clear_stats(CvodeDriver *d);

#endif
