/* Model Exchange: states, derivatives, nominals, event indicators, the event and continuous-time modes. (instance core, instance_internal.h) */
#include "instance_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- Model Exchange ---------------------------------------------------------------------- */

size_t inst_number_of_states(void) { return MODEL_NSTATES; }
size_t inst_number_of_event_indicators(void) { return MODEL_NEVENT_INDICATORS; }

InstStatus inst_set_time(Instance *c, double t)
{
    core_me_settle_inputs(&c->s);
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
    memcpy(x, p.y, sizeof p.y);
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
    core_me_settle_inputs(&c->s);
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
    core_me_settle_inputs(&c->s);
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

InstStatus inst_enter_event_mode(Instance *c)
{
    core_me_settle_inputs(&c->s);
    /* the environment's solver restarts after the event */
    c->s.t_evaluated = -INFINITY;
    c->s.mode = MODE_EVENT;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_update_discrete(Instance *c, int *states_changed, int *terminate, int *next_time_defined,
                                double *next_time)
{
    *states_changed = 0;
    *terminate = 0;
    *next_time_defined = 0;
    *next_time = 0.0;
    if (core_ensure_model(c, "update of the discrete states") != INST_OK) return INST_ERROR;
    EvalPoint p = core_evaluation_point(&c->model, &c->s);
    double *y = p.y;
    ModelReference ref = p.ref;
    /* the model's own event (the environment located an event indicator's
     * crossing, or the inputs jumped): impacts, contacts */
    if (model_event(&c->model, &p.tr, p.t, c->s.rtol, y, &ref))
        LOG_EVENT(c, "t = %s s: an event of the model", TXT_NUM(c->s.time));
    /* only a change of the values is reported (FMI 2.0.4, 3.2.2: true when
     * nothing changed may loop for ever); after an input jump the values are
     * the same and masters restart at the event itself (fmpy does) */
    *states_changed = memcmp(y, c->s.y, sizeof p.y) != 0;
    c->s.input_jump = 0;
    memcpy(c->s.y, y, sizeof p.y);
    c->s.ref = ref;
    c->s.outputs_dirty = 1;
    if (core_update_outputs(c, "update of the discrete states") != INST_OK) return INST_OK;
    return core_check_warnings(c, c->s.time);
}

InstStatus inst_enter_continuous(Instance *c)
{
    c->s.t_evaluated = -INFINITY;
    c->s.input_jump = 0;
    c->s.inputs_pending = 0;
    c->s.mode = MODE_CONTINUOUS;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_completed_integrator_step(Instance *c, int *enter_event_mode, int *terminate)
{
    core_me_settle_inputs(&c->s);
    /* the states are physical and need no event; an input jump after the
     * solver has evaluated past it does (me_inputs_set), as do the model's
     * own events, through its event indicators */
    *enter_event_mode = c->s.input_jump;
    if (*enter_event_mode)
        LOG_EVENT(c, "t = %s s: a step event: the inputs jumped after the solver had evaluated the model past "
                     "this instant",
                  TXT_NUM(c->s.time));
    *terminate = 0;
    c->s.outputs_dirty = 1;
    if (core_update_outputs(c, "completed integrator step") != INST_OK) return INST_OK;
    return core_check_warnings(c, c->s.time);
}
