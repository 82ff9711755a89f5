/* The CVODE driver: BDF with Newton iterations, a dense direct linear solver
 * and the model's analytic Jacobian.  One SUNContext per driver, so that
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
    N_Vector y, abstol;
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
 * (never beyond) and writes the state there to y.  Returns 0, or -1 with
 * msg (the solver's own reason); on failure y is left untouched. */
int cvd_advance(CvodeDriver *d, const DeaTrajectory *tr, double t_end, double y[DEA_NSTATES],
                char *msg, size_t msg_len);
/* Counters since creation or the last cvd_clear_stats; restarts counts
 * every (re)initialisation. */
SolverStats cvd_stats(const CvodeDriver *d);
void cvd_clear_stats(CvodeDriver *d);

#endif
