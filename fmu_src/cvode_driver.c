#include "cvode_driver.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cvode/cvode_ls.h>

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data)
{
    const CvodeDriver *d = user_data;
    double *yd = N_VGetArrayPointer(ydot);
    dea_rhs_states(d->model, &d->traj, t, N_VGetArrayPointer(y), yd);
    for (int i = 0; i < DEA_NODE; ++i)
        if (!isfinite(yd[i])) return 1; /* recoverable: retry smaller */
    return 0;
}

static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user_data,
                    N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)fy, (void)t1, (void)t2, (void)t3;
    const CvodeDriver *d = user_data;
    /* the solved states' block of the model's Jacobian */
    double jac[DEA_NSTATES][DEA_NSTATES], yy[DEA_NSTATES] = {0};
    const double *yv = N_VGetArrayPointer(y);
    for (int i = 0; i < DEA_NODE; ++i) yy[i] = yv[i];
    dea_jacobian(d->model, &d->traj, t, yy, jac);
    for (int i = 0; i < DEA_NODE; ++i)
        for (int j = 0; j < DEA_NODE; ++j) SM_ELEMENT_D(J, i, j) = jac[i][j];
    return 0;
}

/* CVODE's messages go to the driver, never to stderr: the FMI layer decides
 * what reaches the user. */
static void error_handler(int code, const char *module, const char *function, char *text,
                          void *user_data)
{
    CvodeDriver *d = user_data;
    snprintf(d->message, sizeof d->message, "%s %s (code %d): %s", module, function, code, text);
}

static int fail(char *msg, size_t msg_len, const char *what, int flag)
{
    snprintf(msg, msg_len, "CVODE set-up failed in %s (flag %d)", what, flag);
    return -1;
}

int cvd_create(CvodeDriver *d, const DeaModel *model, char *msg, size_t msg_len)
{
    memset(d, 0, sizeof *d);
    d->model = model;
    if (SUNContext_Create(NULL, &d->ctx) != 0) return fail(msg, msg_len, "SUNContext_Create", -1);
    d->y = N_VNew_Serial(DEA_NODE, d->ctx);
    d->abstol = N_VNew_Serial(DEA_NODE, d->ctx);
    d->ydky = N_VNew_Serial(DEA_NODE, d->ctx);
    /* fused vector operations (CVODE clones y): with seven states the cost
     * is in the calls, not the arithmetic */
    if (d->y && N_VEnableFusedOps_Serial(d->y, SUNTRUE) != 0)
        return fail(msg, msg_len, "N_VEnableFusedOps_Serial", -1);
    d->A = SUNDenseMatrix(DEA_NODE, DEA_NODE, d->ctx);
    d->cvode = CVodeCreate(CV_BDF, d->ctx);
    if (!d->y || !d->abstol || !d->ydky || !d->A || !d->cvode) return fail(msg, msg_len, "allocation", -1);
    d->LS = SUNLinSol_Dense(d->y, d->A, d->ctx);
    if (!d->LS) return fail(msg, msg_len, "SUNLinSol_Dense", -1);
    int flag = CVodeSetErrHandlerFn(d->cvode, error_handler, d);
    if (flag != CV_SUCCESS) return fail(msg, msg_len, "CVodeSetErrHandlerFn", flag);
    return 0;
}

void cvd_free(CvodeDriver *d)
{
    if (d->cvode) CVodeFree(&d->cvode);
    if (d->LS) SUNLinSolFree(d->LS);
    if (d->A) SUNMatDestroy(d->A);
    if (d->abstol) N_VDestroy(d->abstol);
    if (d->y) N_VDestroy(d->y);
    if (d->ydky) N_VDestroy(d->ydky);
    if (d->ctx) SUNContext_Free(&d->ctx);
    memset(d, 0, sizeof *d);
}

int cvd_restart(CvodeDriver *d, double t, const double y[DEA_NSTATES],
                const double scale[DEA_NSTATES], double rtol, const SolverLimits *lim, char *msg,
                size_t msg_len)
{
    double *yv = N_VGetArrayPointer(d->y), *av = N_VGetArrayPointer(d->abstol);
    for (int i = 0; i < DEA_NODE; ++i) {
        yv[i] = y[i];
        av[i] = rtol * scale[i];
    }
    d->t_solver = t;
    d->max_steps = lim->max_steps; /* enforced by cvd_advance: CVODE takes one step per call there */
    int flag;
    if (!d->initialised) {
        if ((flag = CVodeInit(d->cvode, rhs, t, d->y)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeInit", flag);
        if ((flag = CVodeSetUserData(d->cvode, d)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeSetUserData", flag);
        if ((flag = CVodeSetLinearSolver(d->cvode, d->LS, d->A)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeSetLinearSolver", flag);
        if ((flag = CVodeSetJacFn(d->cvode, jacobian)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeSetJacFn", flag);
        d->initialised = 1;
    } else {
        /* CVodeReInit zeroes CVODE's counters: keep the totals */
        const SolverStats s = cvd_stats(d);
        d->base = (SolverStats){s.steps, s.rhs_evals, s.jac_evals, 0};
        if (d->stats_cleared) d->base = (SolverStats){0, 0, 0, 0};
        if ((flag = CVodeReInit(d->cvode, t, d->y)) != CV_SUCCESS)
            return fail(msg, msg_len, "CVodeReInit", flag);
    }
    d->stats_cleared = 0;
    d->restarts++;
    if ((flag = CVodeSVtolerances(d->cvode, rtol, d->abstol)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSVtolerances", flag);
    if ((flag = CVodeSetMaxOrd(d->cvode, lim->max_order)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxOrd", flag);
    if ((flag = CVodeSetMaxStep(d->cvode, lim->h_max)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxStep", flag);
    if ((flag = CVodeSetMaxErrTestFails(d->cvode, lim->max_err_test_fails)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxErrTestFails", flag);
    if ((flag = CVodeSetMaxConvFails(d->cvode, lim->max_conv_fails)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxConvFails", flag);
    if ((flag = CVodeSetMaxHnilWarns(d->cvode, -1)) != CV_SUCCESS)
        return fail(msg, msg_len, "CVodeSetMaxHnilWarns", flag);
    return 0;
}

/* Gauss-Legendre nodes and weights on [-1, 1], 2 points: exact for degree 3,
 * fourth order in the step, inside the error CVODE allows the states over
 * the same step (the energy balance holds to 1e-8 at tolerance 1e-9). */
#define GL_POINTS 2
static const double GL_X[GL_POINTS] = {-0.5773502691896258, 0.5773502691896258};
static const double GL_W[GL_POINTS] = {1.0, 1.0};

/* Adds the energies gained over CVODE's last internal step [t0, t1]. */
static int integrate_energies(CvodeDriver *d, double t0, double t1, double e[DEA_NQUAD])
{
    const double half = 0.5 * (t1 - t0), mid = 0.5 * (t0 + t1);
    for (int k = 0; k < GL_POINTS; ++k) {
        const double t = mid + half * GL_X[k];
        if (CVodeGetDky(d->cvode, t, 0, d->ydky) != CV_SUCCESS) return -1;
        double r[DEA_NQUAD];
        dea_energy_rates(d->model, &d->traj, t, N_VGetArrayPointer(d->ydky), r);
        for (int i = 0; i < DEA_NQUAD; ++i) e[i] += half * GL_W[k] * r[i];
    }
    return 0;
}

int cvd_advance(CvodeDriver *d, const DeaTrajectory *tr, double t_end, double y[DEA_NSTATES],
                char *msg, size_t msg_len)
{
    d->traj = *tr;
    d->message[0] = '\0';
    int flag = CVodeSetStopTime(d->cvode, t_end);
    if (flag != CV_SUCCESS) return fail(msg, msg_len, "CVodeSetStopTime", flag);
    double e[DEA_NQUAD];
    for (int i = 0; i < DEA_NQUAD; ++i) e[i] = y[DEA_NODE + i];
    /* one internal step at a time, to integrate the energies over each; the
     * stop time makes the last one land on t_end exactly */
    sunrealtype t_ret = d->t_solver;
    double t_prev = d->t_solver;
    long steps = 0;
    do {
        if (++steps > d->max_steps) {
            snprintf(msg, msg_len, "the solver failed: it needed more than solver.max_steps = %ld internal steps, stopped "
                     "at t = %s s", d->max_steps, DEA_NUM((double)t_ret));
            return -1;
        }
        flag = CVode(d->cvode, t_end, d->y, &t_ret, CV_ONE_STEP);
        if (flag < 0) break;
        if (integrate_energies(d, t_prev, (double)t_ret, e) != 0) {
            snprintf(msg, msg_len, "the solver's interpolation failed at t = %s s", DEA_NUM((double)t_ret));
            return -1;
        }
        t_prev = (double)t_ret;
    } while (t_ret < t_end);
    if (flag < 0) {
        snprintf(msg, msg_len, "the solver failed at t = %s s (flag %d): %s", DEA_NUM((double)t_ret), flag,
                 d->message[0] ? d->message : "no message");
        return -1;
    }
    d->t_solver = (double)t_ret;
    const double *yv = N_VGetArrayPointer(d->y);
    for (int i = 0; i < DEA_NODE; ++i) y[i] = yv[i];
    for (int i = 0; i < DEA_NQUAD; ++i) y[DEA_NODE + i] = e[i];
    return 0;
}

void cvd_clear_stats(CvodeDriver *d)
{
    d->stats_cleared = 1;
    d->restarts = 0;
    d->base = (SolverStats){0, 0, 0, 0};
}

SolverStats cvd_stats(const CvodeDriver *d)
{
    if (d->stats_cleared) return (SolverStats){0, 0, 0, 0};
    SolverStats s = {0, 0, 0, d->restarts};
    if (d->initialised) {
        CVodeGetNumSteps(d->cvode, &s.steps);
        CVodeGetNumRhsEvals(d->cvode, &s.rhs_evals);
        CVodeGetNumJacEvals(d->cvode, &s.jac_evals);
    }
    s.steps += d->base.steps;
    s.rhs_evals += d->base.rhs_evals;
    s.jac_evals += d->base.jac_evals;
    return s;
}
