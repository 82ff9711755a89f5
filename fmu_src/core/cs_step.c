/* The Co-Simulation step: the FMU's clock, continuation, the solver's horizon past t+h, the model's events, early return, Discard. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- Co-Simulation step --------------------------------------------------------------- */

/* t on the FMU's clock: rounded to its resolution there (clock_resolution). */
static double clock_tick(double t)
{
    const double q = core_clock_resolution(t);
    return rint(t / q) * q;
}

/* Whether the new step's inputs continue the last step's trajectory, so that
 * the solver's history stays valid (no restart).  Every input is treated
 * alike (model_inputs_continue: up to rounding, and for a moving position up
 * to what it moves in one tick of the clock).  A step that continues follows
 * the last trajectory from its own anchor: the solver sees the same
 * polynomial whichever master drives it, and nothing accumulates from step
 * to step.  Anything more is a jump, in a as much as in x or V_B: the BDF
 * history of the last trajectory does not describe the new one (a jump in a
 * breaks the smoothness of dC/dt in eq. 4, and the error test on the charge
 * deficit, whose absolute tolerance resolves the current of the slowest
 * stroke, then fails step after step from an order-5 history), so the
 * solver restarts. */
static int continue_last_step(const DynState *s, double clock_start)
{
    return model_inputs_continue(&s->traj, clock_start, &s->inputs, core_clock_resolution(clock_start));
}

/* Whether the solver watches root functions at all: the model's events
 * always, the early returns when allowed. */
static int watches_roots(const Instance *c) { return c->early_return_allowed || MODEL_NEVENT_ROOTS > 0; }

/* How far past the step's end the solver may integrate on this step's
 * trajectory, so that a step ending inside one of its internal steps costs
 * an interpolation instead of a stop and restart of the step there.  The
 * trajectory's continuation past clock_end is what the next step's inputs
 * are tested against (continue_last_step): a step that continues it
 * finds the solver's history valid, and one that does not restarts at its
 * start from the interpolated state, so nothing computed past the end on
 * a trajectory that the next step contradicts is ever used.  The horizon
 * reaches ten of CVODE's next internal steps (its largest growth per step)
 * and at least one more step of the same length, where the trajectory stays
 * inside the model's domain; otherwise the step ends exactly at
 * clock_end.  Not limited by stopTime: the results must not depend on
 * whether a master declares one (nothing past it is ever reported).  Only
 * asked when the solver has to step. */
static double lookahead_horizon(Instance *c, const ModelTrajectory *tr, double clock_start, double clock_end)
{
    if (solver_time(c->solver) >= clock_end) return clock_end; /* no internal step needed */
    const double horizon = clock_end + fmax(clock_end - clock_start, 10.0 * solver_next_step(c->solver));
    if (!(horizon > clock_end)) return clock_end;
    if (horizon <= c->ctx->checked_until) return horizon; /* this trajectory, checked that far */
    char msg[8];
    if (model_check_interval(&c->model, tr, clock_end, horizon, msg, sizeof msg) != 0) return clock_end;
    c->ctx->checked_until = horizon;
    return horizon;
}

/* CVODE's relative tolerance in Co-Simulation: a tenth of the FMU's.  A
 * step that ends inside an internal step no longer caps CVODE's steps at
 * the communication step, and with its longer steps the global error per
 * unit of local tolerance grows: measured against tolerance-1e-12 runs on
 * the work cycle and the ramp-hold tests, a tenth keeps the worst output at
 * least as close as stopping at every t+h did (docs/performance.md), for
 * 2 % more instructions per 1 ms step.
 * Not below 1e-12 unless the FMU's own tolerance is: at 1e-13 CVODE's first
 * step after a kink can fall below the resolution of the time. */
static double solver_tolerance(double rtol) { return fmin(rtol, fmax(0.1 * rtol, 1e-12)); }

/* (Re)starts the solver at t from y, referring to ref. */
static InstStatus restart_solver(Instance *c, const char *fn, double t, const double *y, const ModelReference *ref,
                                 const SolverLimits *lim)
{
    if (core_fit_solver(c, fn) != INST_OK) return INST_ERROR;
    double scale[MODEL_NSTATES];
    const ModelInputs at = model_inputs_at(&c->ctx->traj, t);
    model_scales(&c->model, &at, y, scale);
    c->ctx->ref = *ref;
    SolverFastMode fast;
    const int split = model_fast_mode(&c->model, &c->ctx->traj, t, y, &fast);
    if (solver_restart(c->solver, t, y, scale, solver_tolerance(c->s.rtol), lim, watches_roots(c),
                       split ? &fast : NULL, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: %s", fn, c->msg);
        return INST_ERROR;
    }
    return INST_OK;
}

/* What a completed step changes in the state, for putting it back when the
 * step's end is refused. */
typedef struct {
    double y[MODEL_NSTATES];
    ModelReference ref;
    ModelTrajectory traj;
    double time, last_successful_time, last_h, tau_out;
    int restart_pending, mode;
} StepStart;

static StepStart step_start_of(const DynState *s)
{
    StepStart b;
    memcpy(b.y, s->y, sizeof b.y);
    b.ref = s->ref;
    b.traj = s->traj;
    b.time = s->time, b.last_successful_time = s->last_successful_time, b.last_h = s->last_h, b.tau_out = s->tau_out;
    b.restart_pending = s->restart_pending, b.mode = s->mode;
    return b;
}

static void restore_step_start(DynState *s, const StepStart *b)
{
    memcpy(s->y, b->y, sizeof s->y);
    s->ref = b->ref;
    s->traj = b->traj;
    s->time = b->time, s->last_successful_time = b->last_successful_time, s->last_h = b->last_h, s->tau_out = b->tau_out;
    s->restart_pending = b->restart_pending, s->mode = b->mode;
}

/* A step refused or failed (FMI 2.0.4 4.2.2 fmi2Discard, FMI 3.0 4.2.4): the
 * FMU stays exactly at the step's start; after a failed integration the
 * next step restarts the solver there. */
#if defined(__GNUC__)
#define COLD_PATH __attribute__((cold))
#define NOT_INLINED __attribute__((noinline))
#else
#define COLD_PATH
#define NOT_INLINED
#endif
static COLD_PATH InstStatus step_refused(Instance *c, int restart)
{
    if (restart) c->s.restart_pending = 1;
    c->s.mode = MODE_STEP_FAILED;
    return INST_DISCARD;
}

/* The step's arguments and what refuses it before any integration: its
 * size, its start, the FMU's clock there, solver.h_max, stopTime and the
 * inputs.  INST_OK with the step's ends on the FMU's clock. */
static InstStatus check_step(Instance *c, const char *fn, double t, double h, double *clock_start, double *clock_end,
                             int *continuous, InstStepResult *result)
{
    DynState *s = &c->s;
    if (!(isfinite(h) && h > 0.0)) {
        LOG_ERR(c, "%s: communicationStepSize = %g is out of range: allowed range is (0, inf)", fn, h);
        return INST_ERROR;
    }
    if (!(fabs(t - s->time) <= 1e-9 * model_larger(1.0, fabs(s->time)))) {
        LOG_ERR(c, "%s: currentCommunicationPoint = %s s is not the FMU's time %s s (the last communication point)", fn,
                TXT_NUM(t), TXT_NUM(s->time));
        return INST_ERROR;
    }
    /* The solver runs on the FMU's clock, which ticks in 2^-40 of the time's
     * magnitude (about a picosecond per second): masters whose communication
     * points differ only by rounding (k*h in integer nanoseconds, start + n*h,
     * a running sum) give CVODE the same times and so get the same results.
     * The master's own times are what the FMU reports. */
    const double t_end = t + h;
    *clock_start = clock_tick(t), *clock_end = clock_tick(t_end);
    if (!(*clock_end > *clock_start)) {
        LOG_ERR(c, "%s: communicationStepSize = %s s is below the FMU's clock resolution at t = %s s", fn, TXT_NUM(h),
                TXT_NUM(t));
        return INST_ERROR;
    }
    /* a largest internal step below the clock's resolution at the step's
     * end could not advance the time there (bounded work, docs/performance.md) */
    if (s->solver.h_max > 0.0 && s->solver.h_max < core_clock_resolution(*clock_end)) {
        const double tick_end = core_clock_resolution(*clock_end);
        LOG_DISCARD(c, "%s at t = %s s refused: solver.h_max = %s s is below the FMU's clock resolution there, "
                       "2^-40 max(1, |t|) = %s s: internal steps that short cannot advance the time; allowed is 0 "
                       "(no limit) or h_max >= %s s up to this step's end",
                    fn, TXT_NUM(s->time), TXT_NUM(s->solver.h_max), TXT_NUM(tick_end), TXT_NUM(tick_end));
        return step_refused(c, 0);
    }
    if (s->stop_time_defined && t_end > s->stop_time + 1e-9 * fmax(1.0, fabs(s->stop_time))) {
        LOG_DISCARD(c, "%s: the step to t = %s s goes past stopTime = %s s", fn, TXT_NUM(t_end), TXT_NUM(s->stop_time));
        s->terminated = 1;
        result->terminate = 1;
        return step_refused(c, 0);
    }
    /* inputs that continue the last trajectory within the span checked for
     * it are that trajectory's, up to rounding, and the step uses the
     * trajectory itself: they are checked already */
    *continuous = !s->restart_pending && continue_last_step(s, *clock_start);
    const int known = *continuous && *clock_end <= c->ctx->checked_until;
    if (!known && model_check_inputs(&c->model, &s->inputs, c->msg, sizeof c->msg) != 0) {
        LOG_DISCARD(c, "%s at t = %s s refused: %s", fn, TXT_NUM(s->time), c->msg);
        return step_refused(c, 0);
    }
    return INST_OK;
}

/* The step's trajectory: the last one if the inputs continue it, else a
 * new one from the step's start, inside the domain to the step's end; on a
 * new one the physical state is re-expressed for it and the solver
 * restarts. */
static InstStatus start_trajectory(Instance *c, const char *fn, double clock_start, double clock_end, int continuous,
                                   ModelTrajectory *tr)
{
    DynState *s = &c->s;
    *tr = continuous ? s->traj : (ModelTrajectory){clock_start, s->inputs};
    /* the step inside the domain: known already where it continues the last
     * trajectory within the span checked for it (every change of the model
     * or the state starts a new trajectory: restart_pending) */
    const int known = continuous && clock_end <= c->ctx->checked_until;
    if (!known && model_check_interval(&c->model, tr, clock_start, clock_end, c->msg, sizeof c->msg) != 0) {
        LOG_DISCARD(c, "%s at t = %s s refused: %s", fn, TXT_NUM(s->time), c->msg);
        return step_refused(c, 0);
    }
    c->ctx->traj = *tr;
    c->ctx->checked_until = continuous ? fmax(c->ctx->checked_until, clock_end) : clock_end;
    if (continuous) return INST_OK;
    /* the physical state is continuous across a jump of the inputs:
     * re-express it for the new start, and let the model see whether the
     * jump is an event of its own (a contact that ends) */
    const ModelReference start = model_reference_at(&s->ref, &tr->in);
    model_rebase(&c->model, s->y, &s->ref, &start);
    s->ref = start;
    if (model_event(&c->model, tr, clock_start, s->rtol, s->y, &s->ref))
        LOG_EVENT(c, "t = %s s: an event of the model at the inputs' jump", TXT_NUM(s->time));
    if (restart_solver(c, fn, clock_start, s->y, &s->ref, &s->solver) != INST_OK) return INST_ERROR;
    LOG_RESTART(c, "t = %s s: solver restarted (inputs discontinuous or state restored)", TXT_NUM(s->time));
    s->restart_pending = 0;
    return INST_OK;
}

/* Where the integration of a step ended. */
typedef struct {
    double y[MODEL_NSTATES];
    ModelReference ref;
    double t_reached;
    int root;         /* the root that ended it, or -1 */
    int restart_next; /* an event at the step's end changed the state */
} StepEnd;

/* Integrates the step on its trajectory from s->y (a copy: s->y stays for
 * a failed step), through the model's events inside it, to its end or an
 * early return's root.  solver.max_steps bounds the internal steps of the
 * whole doStep, the advances between the events together. */
static InstStatus integrate_step(Instance *c, const char *fn, const ModelTrajectory *tr, double t, double h,
                                 double clock_start, double clock_end, StepEnd *e)
{
    DynState *s = &c->s;
    const SolverLimits lim = s->solver; /* SolverParams is SolverLimits (model_api.h) */
    memcpy(e->y, s->y, sizeof e->y);
    e->ref = s->ref;
    e->restart_next = 0;
    int events = 0;
    const long steps_at_start = solver_stats(c->solver).steps;
    long budget = lim.max_steps;
    for (;;) {
        e->t_reached = clock_end;
        e->root = -1;
        solver_set_step_budget(c->solver, budget);
        const double horizon = lookahead_horizon(c, tr, clock_start, clock_end);
        if (solver_advance(c->solver, clock_end, horizon, e->y, &e->t_reached, &e->root, c->msg, sizeof c->msg) != 0) {
            LOG_DISCARD(c, "%s from t = %s s with h = %s s failed: %s; the FMU stays at t = %s s, retry with a "
                           "smaller step or looser solver limits",
                        fn, TXT_NUM(s->time), TXT_NUM(h), c->msg, TXT_NUM(s->time));
            return step_refused(c, 1);
        }
        if (!(e->root >= 0 && e->root < MODEL_NEVENT_ROOTS)) return INST_OK;
        /* an event of the model inside the step: the state updated there
         * (an impact, the start or end of a contact) and the solver
         * restarted from it; the step goes on to its end */
        if (++events > INST_MAX_EVENTS_PER_STEP) {
            LOG_DISCARD(c, "%s from t = %s s with h = %s s refused: more than %d events of the model within the step "
                           "(t = %s s, %s): the FMU stays at t = %s s",
                        fn, TXT_NUM(s->time), TXT_NUM(h), INST_MAX_EVENTS_PER_STEP,
                        TXT_NUM(t + (e->t_reached - clock_start)), model_root_name(e->root), TXT_NUM(s->time));
            return step_refused(c, 1);
        }
        const int changed = model_event(&c->model, tr, e->t_reached, s->rtol, e->y, &e->ref);
        LOG_EVENT(c, "t = %s s: %s%s", TXT_NUM(t + (e->t_reached - clock_start)), model_root_name(e->root),
                  changed ? "" : " (no change)");
        if (e->t_reached >= clock_end) {
            e->restart_next = changed; /* at the step's end: the next step starts from the new state */
            return INST_OK;
        }
        budget = lim.max_steps - (solver_stats(c->solver).steps - steps_at_start);
        if (budget < 1) {
            LOG_DISCARD(c, "%s from t = %s s with h = %s s failed: it needed more than solver.max_steps = %d internal "
                           "steps across %d events of the model; the FMU stays at t = %s s",
                        fn, TXT_NUM(s->time), TXT_NUM(h), lim.max_steps, events, TXT_NUM(s->time));
            return step_refused(c, 1);
        }
        if (restart_solver(c, fn, e->t_reached, e->y, &e->ref, &lim) != INST_OK) return INST_ERROR;
    }
}

/* The step's end is taken only if the state and every output are finite:
 * an overflow is the model leaving its domain, and the FMU stays at the
 * step's start as for any other refused step.  The end is written into the
 * state and put back as it was if refused (the rare case): a copy of what a
 * step changes, not of the whole state twice. */
static InstStatus finish_step(Instance *c, const char *fn, const ModelTrajectory *tr, double t, double h,
                              double clock_start, double clock_end, const StepEnd *e, InstStepResult *result)
{
    DynState *s = &c->s;
    const int early = e->root >= MODEL_NEVENT_ROOTS && e->t_reached < clock_end;
    const StepStart before = step_start_of(s);
    memcpy(s->y, e->y, sizeof e->y);
    const ModelInputs at_end = model_inputs_at(tr, e->t_reached);
    s->ref = model_reference_at(&e->ref, &at_end);
    s->restart_pending = e->restart_next;
    s->time = early ? t + (e->t_reached - clock_start) : t + h;
    s->last_successful_time = s->time;
    s->traj = *tr;
    s->last_h = e->t_reached - clock_start;
    s->tau_out = e->t_reached - tr->t0;
    s->mode = MODE_STEP_COMPLETE;
    /* x * 0 is 0 for a finite x and NaN otherwise: one multiply-add per
     * state decides, the states are searched only for the message */
    double zero_if_finite = 0.0;
    for (int i = 0; i < MODEL_NSTATES; ++i) zero_if_finite += e->y[i] * 0.0;
    int bad = -1;
    for (int i = 0; i < MODEL_NSTATES && !(zero_if_finite == 0.0); ++i)
        if (!isfinite(e->y[i]) && bad < 0) bad = i;
    ModelOutputs out;
    SolverCounters counters;
    if (bad >= 0) {
        snprintf(c->msg, sizeof c->msg, "the solver state %d = %g is not finite at the step's end", bad, e->y[bad]);
    } else if (core_compute_outputs_checked(c, s, &out, &counters, 1, c->msg, sizeof c->msg) == 0) {
        /* (the inputs at the end were checked with the step's interval) */
        s->outputs = out;
        s->counters = counters;
        s->outputs_dirty = 0;
        s->stale_warned = 0;
        if (early) {
            result->early_return = 1;
            LOG_EVENT(c, "t = %s s: early return, %s", TXT_NUM(s->time), model_root_name(e->root));
        }
        result->last_successful_time = s->time;
        return core_check_warnings(c, s->time);
    }
    restore_step_start(s, &before);
    LOG_DISCARD(c, "%s from t = %s s with h = %s s refused: %s; the FMU stays at t = %s s", fn, TXT_NUM(s->time),
                TXT_NUM(h), c->msg, TXT_NUM(s->time));
    return step_refused(c, 1);
}

/* Kept out of the shims' doStep (not inlined into it): with its four parts
 * inlined in turn it costs 6 fewer instructions per 1 ms step that way
 * (callgrind, 2,756 against 2,762). */
NOT_INLINED InstStatus inst_do_step(Instance *c, const char *fn, double t, double h, InstStepResult *result)
{
    result->early_return = 0;
    result->terminate = 0;
    result->last_successful_time = c->s.time;
    double clock_start, clock_end;
    int continuous;
    ModelTrajectory tr;
    StepEnd end;
    InstStatus st = check_step(c, fn, t, h, &clock_start, &clock_end, &continuous, result);
    if (st == INST_OK) st = start_trajectory(c, fn, clock_start, clock_end, continuous, &tr);
    if (st == INST_OK) st = integrate_step(c, fn, &tr, t, h, clock_start, clock_end, &end);
    if (st == INST_OK) st = finish_step(c, fn, &tr, t, h, clock_start, clock_end, &end, result);
    return st;
}

double inst_last_successful_time(const Instance *c) { return c->s.last_successful_time; }
int inst_terminated(const Instance *c) { return c->s.terminated; }
