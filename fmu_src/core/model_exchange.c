/* Model Exchange: states, derivatives, nominals, event indicators, the event and continuous-time modes. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- Model Exchange ---------------------------------------------------------------------- */

size_t inst_number_of_states(void) { return MODEL_NSTATES; }
size_t inst_number_of_event_indicators(void) { return MODEL_NEVENT_INDICATORS; }

/* Whether a master whose solver has evaluated the model up to t_evaluated
 * with the old inputs must restart it at a jump of the inputs now.  Over
 * that stretch T its history lacks the rates' change df, so its states are
 * off by the deviation d' = J d + df grown from 0, estimated by one
 * backward-Euler step, d = (I - T J)^-1 T df: stiff-aware, so that the
 * charge, which follows V_B within R_E C, and the energies it feeds count
 * with their relaxation, not with the whole stretch.  It is measured as the
 * master measures its local errors, CVODE's root mean square over the
 * states of d / (rtol (|y| + nominal)): masters take their absolute
 * tolerances from the nominals (FMI 2.0.4, 3.2.2, "absoluteTolerance[i] =
 * 0.01*tolerance*x_nominal[i]"; fmpy and fmusim use rtol * nominal).  The
 * jump is left to the master's error control only below a tenth of that
 * weight: its next step starts from a history that is off by d, and BDF's
 * error estimate of that step is several times d (a stiff state that must
 * move to a new equilibrium keeps failing the error test until the step
 * resolves its relaxation).  At one weight, stock fmpy's CVODE failed its
 * error test seven times in a row after an acceleration's jump at rtol
 * 1e-10; at a tenth every run of tests/python/test_model_exchange_in_fmpy.py
 * completes.  A voltage step, or an acceleration's jump once the solver's
 * steps have grown, is orders of magnitude above it; a smooth motion
 * sampled every millisecond is below it.  df is judged at both ends of the
 * stretch (an acceleration's jump grows along it). */
#define ABSORBED_FRACTION 0.1
static int jump_needs_restart(Instance *c)
{
    if (!c->model_valid) return 1;
    const DynState *s = &c->s;
    const double T = s->t_evaluated - s->time;
    const EvalPoint p = core_evaluation_point(&c->model, s);
    double nominal[MODEL_NSTATES], J[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    double step[MODEL_NSTATES * MODEL_NSTATES];
    model_nominals(&c->model, nominal);
    model_rates_partials(&c->model, &p.tr, p.t, &p.ref, p.y, J, Jin);
    for (int i = 0; i < MODEL_NSTATES; ++i)
        for (int j = 0; j < MODEL_NSTATES; ++j) step[i * MODEL_NSTATES + j] = (i == j) - T * J[i][j];
    const double ends[2] = {p.t, s->t_evaluated};
    for (int e = 0; e < 2; ++e) {
        double now[MODEL_NSTATES], before[MODEL_NSTATES], d[MODEL_NSTATES];
        model_rates(&c->model, &p.tr, ends[e], &p.ref, p.y, now);
        model_rates(&c->model, &s->pending_from, ends[e], &p.ref, p.y, before);
        for (int i = 0; i < MODEL_NSTATES; ++i) d[i] = T * (now[i] - before[i]);
        if (solver_dense_solve(MODEL_NSTATES, step, d) != 0) return 1;
        double sum = 0.0;
        for (int i = 0; i < MODEL_NSTATES; ++i) {
            const double r = d[i] / (s->rtol * (fabs(s->y[i]) + nominal[i])); /* the environment's state */
            sum += r * r;
        }
        if (!(sum <= ABSORBED_FRACTION * ABSORBED_FRACTION * MODEL_NSTATES)) return 1; /* NaN included */
    }
    return 0;
}

/* Inputs set since the last evaluation (core_me_inputs_set), judged
 * together.  Inputs that continue the trajectory up to rounding keep it
 * (and its anchor, as in Co-Simulation).  Inputs that jump take effect at
 * once; a master that sets them as it evaluates, forward in time, needs
 * nothing more, but one that applies them only at its communication points
 * (fmpy, fmusim) has by then evaluated the model past this instant with the
 * old inputs: when that matters to its error control (jump_needs_restart),
 * the FMU asks for a step event (CompletedIntegratorStep's enterEventMode),
 * at which such masters restart their solver here.  The states are
 * physical and stay as they are. */
void core_me_settle_inputs(Instance *c)
{
    DynState *s = &c->s;
    if (!s->inputs_pending) return;
    s->inputs_pending = 0;
    if (model_inputs_continue(&s->pending_from, s->time, &s->inputs, core_clock_resolution(s->time))) {
        s->traj = s->pending_from;
        return;
    }
    if (s->t_evaluated > s->time + core_clock_resolution(s->time) && jump_needs_restart(c)) s->input_jump = 1;
}

InstStatus inst_set_time(Instance *c, double t)
{
    core_me_settle_inputs(c);
    c->s.time = t;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

static int check_count(Instance *c, const char *fn, size_t n, size_t expected, const char *what)
{
    if (n == expected) return 1;
    LOG_ERR(c, "%s: %zu %s given, the FMU has %zu", fn, n, what, expected);
    return 0;
}

InstStatus inst_set_states(Instance *c, const char *fn, const double x[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "continuous states")) return INST_ERROR;
    memcpy(c->s.y, x, sizeof c->s.y);
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_get_states(Instance *c, const char *fn, double x[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "continuous states")) return INST_ERROR;
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    const EvalPoint p = core_evaluation_point(&c->model, &c->s);
    core_me_states(&c->s, &p, &c->model, x);
    return INST_OK;
}

/* The point of Model Exchange now (core_evaluation_point), checked: 0, or
 * -1 with msg. */
static int me_point(Instance *c, EvalPoint *p)
{
    *p = core_evaluation_point(&c->model, &c->s);
    const ModelInputs at = model_inputs_at(&p->tr, p->t);
    if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) != 0) return -1;
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(p->y[i])) {
            snprintf(c->msg, sizeof c->msg, "continuous state %d = %g is not finite", i, p->y[i]);
            return -1;
        }
    return 0;
}

InstStatus inst_get_derivatives(Instance *c, const char *fn, double dx[], size_t n)
{
    core_me_settle_inputs(c);
    if (!check_count(c, fn, n, MODEL_NSTATES, "derivatives")) return INST_ERROR;
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    EvalPoint p;
    if (me_point(c, &p) != 0) {
        LOG_DISCARD(c, "%s at t = %s s: %s", fn, TXT_NUM(c->s.time), c->msg);
        return INST_DISCARD;
    }
    model_rates(&c->model, &p.tr, p.t, &p.ref, p.y, dx);
    if (c->s.mode == MODE_CONTINUOUS) c->s.t_evaluated = fmax(c->s.t_evaluated, c->s.time);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(dx[i])) {
            LOG_DISCARD(c, "%s at t = %s s: the derivative of state %zu = %g is not finite: the model leaves its "
                           "domain there",
                        fn, TXT_NUM(c->s.time), i, dx[i]);
            return INST_DISCARD;
        }
    return INST_OK;
}

InstStatus inst_get_nominals(Instance *c, const char *fn, double nominal[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "nominals")) return INST_ERROR;
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    /* from the parameters alone: the same in every mode of a run */
    model_nominals(&c->model, nominal);
    return INST_OK;
}

InstStatus inst_get_event_indicators(Instance *c, const char *fn, double z[], size_t n)
{
    core_me_settle_inputs(c);
    if (!check_count(c, fn, n, MODEL_NEVENT_INDICATORS, "event indicators")) return INST_ERROR;
#if MODEL_NEVENT_INDICATORS > 0
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    double g[MODEL_NROOTS];
    EvalPoint p;
    if (!(c->s.mode & MODE_RUNNING)) {
        p = core_evaluation_point(&c->model, &c->s);
    } else if (me_point(c, &p) != 0) {
        LOG_DISCARD(c, "%s at t = %s s: %s", fn, TXT_NUM(c->s.time), c->msg);
        return INST_DISCARD;
    }
    /* the event indicators are the model's event roots */
    model_roots(&c->model, &p.tr, p.t, &p.ref, p.y, g);
    for (size_t i = 0; i < n; ++i) {
        z[i] = g[i];
        if (!isfinite(z[i])) {
            LOG_DISCARD(c, "%s at t = %s s: event indicator %zu = %g is not finite", fn, TXT_NUM(c->s.time), i, z[i]);
            return INST_DISCARD;
        }
    }
#else
    (void)z;
#endif
    return INST_OK;
}

/* Whether the states' own rates of decay have moved, since the
 * environment's solver last restarted, by more than its Newton iteration
 * follows.  An implicit master (CVODE's BDF in fmpy, fmusim, Dymola's DASSL)
 * keeps the Jacobian it computed, for up to 50 steps in CVODE, and accepts
 * a step after one Newton iteration when the first correction is small.
 * With the Newton matrix I - gamma J_old and the true J, the iteration
 * contracts by |(J - J_old) / J_old| on a stiff state (gamma |J| >> 1).  The
 * charge's rate, -(1/R_E + 1/R_L) / C_DE(x), moves with the capacitance,
 * which grows as lambda^2 along the stroke: on a steady ramp from 14 to 36
 * mm, 6.6 times.  Measured in stock fmpy 0.3.32 (ramp at 5 mm/s, 4 kV, rtol
 * 1e-6): one Jacobian evaluation from 0 to 3.35 s while steps grew to the
 * 0.16 s limit, one Newton iteration per step, the step's correction only
 * C_old / C of what it should be, so the charge kept most of the
 * predictor's error and its error estimate saw a fraction of it; q drifted
 * to 36 rtol of its range until an error-test failure forced a new
 * Jacobian.  A step event at a drift of STIFFNESS_DRIFT lets the master
 * restart with a fresh Jacobian (fmpy and fmusim do), so that one iteration
 * leaves at most that fraction of the correction.  Only decaying modes
 * count (J_ii < 0): an undamped or growing entry has no such iteration. */
#define STIFFNESS_DRIFT 0.15
static void stiffness_diagonal(Instance *c, double diagonal[MODEL_NSTATES])
{
    const EvalPoint p = core_evaluation_point(&c->model, &c->s);
    double J[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    model_rates_partials(&c->model, &p.tr, p.t, &p.ref, p.y, J, Jin);
    for (int i = 0; i < MODEL_NSTATES; ++i) diagonal[i] = isfinite(J[i][i]) ? J[i][i] : 0.0;
}

/* The reference the drift is judged against: taken where the master
 * restarts (Continuous-Time Mode entered), or at the first completed step
 * after it if the model was not built then. */
static void take_stiffness_reference(Instance *c)
{
    stiffness_diagonal(c, c->s.stiffness_ref);
    c->s.stiffness_ref_set = 1;
}

static int stiffness_drifted(Instance *c)
{
    DynState *s = &c->s;
    if (!c->model_valid || s->mode != MODE_CONTINUOUS) return 0;
    if (!s->stiffness_ref_set) {
        take_stiffness_reference(c);
        return 0;
    }
    double now[MODEL_NSTATES];
    stiffness_diagonal(c, now);
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (s->stiffness_ref[i] < 0.0 && fabs(now[i] / s->stiffness_ref[i] - 1.0) > STIFFNESS_DRIFT) return 1;
    return 0;
}

/* Whether the offsets the states are measured from (model_me_offsets)
 * would now be further from those taken than the model's limit: the states
 * have then grown by as much, and the master's error weights with them.  A
 * step event lets the FMU take them again (inst_update_discrete). */
static int offsets_stale(Instance *c)
{
    if (!c->model_valid || c->s.mode != MODE_CONTINUOUS) return 0;
    const EvalPoint p = core_evaluation_point(&c->model, &c->s);
    double offset[MODEL_NSTATES], limit[MODEL_NSTATES];
    model_me_offsets(&c->model, &p.tr, p.t, &p.ref, p.y, offset, limit);
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!(fabs(offset[i] - c->s.me_offset[i]) <= limit[i])) return 1;
    return 0;
}

InstStatus inst_enter_event_mode(Instance *c)
{
    core_me_settle_inputs(c);
    /* the environment's solver restarts after the event */
    c->s.t_evaluated = -INFINITY;
    c->s.mode = MODE_EVENT;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_update_discrete(Instance *c, int *states_changed, int *nominals_changed, int *terminate,
                                int *next_time_defined, double *next_time)
{
    *states_changed = 0;
    *nominals_changed = 0;
    *terminate = 0;
    *next_time_defined = 0;
    *next_time = 0.0;
    if (core_ensure_model(c, "update of the discrete states") != INST_OK) return INST_ERROR;
    EvalPoint p = core_evaluation_point(&c->model, &c->s);
    double y[MODEL_NSTATES];
    memcpy(y, p.y, sizeof y);
    ModelReference ref = p.ref;
    /* the model's own event (the environment located an event indicator's
     * crossing, or the inputs jumped): impacts, contacts */
    if (model_event(&c->model, &p.tr, p.t, c->s.rtol, y, &ref))
        LOG_EVENT(c, "t = %s s: an event of the model", TXT_NUM(c->s.time));
    /* the states measured again from their values here (model_me_offsets):
     * the environment restarts its solver at an event, so the offsets move
     * only at one, and the physical state, and every output, stays */
    double offset[MODEL_NSTATES], x[MODEL_NSTATES];
    core_me_measure(&c->model, &p.tr, p.t, &ref, y, offset, x);
    const int same_offsets = memcmp(offset, c->s.me_offset, sizeof offset) == 0;
    if (same_offsets && memcmp(y, p.y, sizeof p.y) == 0)
        memcpy(x, c->s.y, sizeof x); /* nothing moved: the values as set, bit for bit */
    /* only a change of the values is reported (FMI 2.0.4, 3.2.2: true when
     * nothing changed may loop for ever); after an input jump on a state
     * that has not moved the values are the same and masters restart at the
     * event itself (fmpy does) */
    *states_changed = memcmp(x, c->s.y, sizeof x) != 0;
    /* the nominals come from the parameters alone (model_nominals), which
     * are fixed after initialisation, so no event moves them (FMI 2.0.4
     * 3.2.2: a checker that copies nominals into its state vector on a true
     * flag is misled by one that is not so) */
    *nominals_changed = 0;
    c->s.input_jump = 0;
    memcpy(c->s.y, x, sizeof x);
    memcpy(c->s.me_offset, offset, sizeof offset);
    c->s.ref = ref;
    c->s.outputs_dirty = 1;
    if (core_refresh_outputs(c, "update of the discrete states") != INST_OK) return INST_OK;
    return core_check_warnings(c, c->s.time);
}

InstStatus inst_enter_continuous(Instance *c)
{
    /* the environment's solver restarts here, with a new Jacobian */
    c->s.stiffness_ref_set = 0;
    if (c->model_valid) take_stiffness_reference(c);
    c->s.t_evaluated = -INFINITY;
    c->s.input_jump = 0;
    c->s.inputs_pending = 0;
    c->s.mode = MODE_CONTINUOUS;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_completed_integrator_step(Instance *c, int *enter_event_mode, int *terminate)
{
    core_me_settle_inputs(c);
    const int stiffness_event = !c->s.input_jump && stiffness_drifted(c);
    if (stiffness_event)
        LOG_EVENT(c, "t = %s s: a step event: the states' rates of decay moved by more than %g since the solver's "
                     "last restart, more than one Newton iteration on its old Jacobian follows",
                  TXT_NUM(c->s.time), STIFFNESS_DRIFT);
    const int offset_event = !c->s.input_jump && !stiffness_event && offsets_stale(c);
    if (offset_event)
        LOG_EVENT(c, "t = %s s: a step event: the states have moved from what they are measured from by more than "
                     "the model's limit",
                  TXT_NUM(c->s.time));
    /* the states depend on no input and need no event of their own but to be
     * measured again (offsets_stale); an input jump after the solver has
     * evaluated past it does when it matters to the solver's error control
     * (core_me_settle_inputs, jump_needs_restart), as do the model's own
     * events, through its event indicators */
    *enter_event_mode = c->s.input_jump || stiffness_event || offset_event;
    if (c->s.input_jump)
        LOG_EVENT(c, "t = %s s: a step event: the inputs jumped after the solver had evaluated the model past "
                     "this instant, by more than its error control absorbs",
                  TXT_NUM(c->s.time));
    *terminate = 0;
    c->s.outputs_dirty = 1;
    if (core_refresh_outputs(c, "completed integrator step") != INST_OK) return INST_OK;
    return core_check_warnings(c, c->s.time);
}
