/* Getters and setters: values by reference, inputs as a trajectory. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- getters and setters ----------------------------------------------------------- */

/* The value of a local (a continuous state or its derivative) now. */
static int local_value(Instance *c, const VarInfo *v, double *value)
{
    core_me_settle_inputs(c);
    EvalPoint p = core_evaluation_point(&c->model, &c->s);
    if (c->s.mode & (MODE_INSTANTIATED | MODE_INIT)) {
        /* the initial state holds only for inputs inside the domain */
        const ModelInputs at = model_inputs_at(&p.tr, p.t);
        if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) != 0) return -1;
    }
    const ModelTrajectory tr = p.tr;
    const double t = p.t;
    double *y = p.y;
    ModelReference ref = p.ref;
    /* the states as the table declares them: physical in every interface */
    const ModelReference physical = model_physical_reference(&ref);
    model_rebase(&c->model, y, &ref, &physical);
    ref = physical;
    if (v->group == VG_STATE && c->s.kind == KIND_MODEL_EXCHANGE) {
        double x[MODEL_NSTATES]; /* the environment's states */
        core_me_states(&c->s, &p, &c->model, x);
        *value = x[v->offset];
    } else if (v->group == VG_STATE) {
        *value = y[v->offset];
    } else if (v->group == VG_INDICATOR) {
        double g[MODEL_NROOTS > 0 ? MODEL_NROOTS : 1];
        model_roots(&c->model, &tr, t, &ref, y, g);
        *value = g[v->offset];
    } else {
        double ydot[MODEL_NSTATES];
        model_rates(&c->model, &tr, t, &ref, y, ydot);
        *value = ydot[v->offset];
    }
    return 0;
}

InstStatus inst_get_real(Instance *c, const char *fn, const unsigned vr[], size_t n, double value[])
{
    core_me_settle_inputs(c);
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] == INST_TIME_VR) { /* the independent variable (FMI 3 declares it) */
            value[i] = c->s.time;
            continue;
        }
        const VarInfo *v = core_lookup(c, fn, vr[i], VT_REAL);
        if (!v) return INST_ERROR;
        if (v->causality == VC_OUTPUT) {
            const InstStatus s = core_refresh_outputs(c, fn);
            if (s == INST_ERROR) return INST_ERROR;
            if (s > status) status = s;
        }
        if (v->causality == VC_LOCAL) {
            if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
            int refused = local_value(c, v, &value[i]) != 0;
            if (!refused && !isfinite(value[i])) {
                /* a rate that overflows at this point: say so, with where */
                snprintf(c->msg, sizeof c->msg, "it would be %g at t = %s s, not finite: the model leaves its "
                         "domain there", value[i], TXT_NUM(c->s.time));
                refused = 1;
            }
            if (refused) {
                LOG_WARN(c, "%s: %s is not available here: %s", fn, v->name, c->msg);
                value[i] = 0.0;
                status = INST_WARNING;
            }
            continue;
        }
        value[i] = *(const double *)core_var_address(&c->s, v);
        if (!isfinite(value[i])) { /* only an input can be: as the caller set it */
            LOG_WARN(c, "%s: input %s = %g is not finite (as set); a step will refuse it", fn, v->name, value[i]);
            status = INST_WARNING;
        }
    }
    return status;
}

static InstStatus get_int_like(Instance *c, const char *fn, VarType type, const unsigned vr[], size_t n, int value[])
{
    core_me_settle_inputs(c);
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = core_lookup(c, fn, vr[i], type);
        if (!v) return INST_ERROR;
        if (v->causality == VC_OUTPUT) {
            const InstStatus s = core_refresh_outputs(c, fn);
            if (s == INST_ERROR) return INST_ERROR;
            if (s > status) status = s;
        }
        value[i] = *(const int *)core_var_address(&c->s, v);
    }
    return status;
}

InstStatus inst_get_int(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[])
{
    return get_int_like(c, fn, VT_INTEGER, vr, n, value);
}

InstStatus inst_get_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[])
{
    return get_int_like(c, fn, VT_BOOLEAN, vr, n, value);
}

const char *inst_mode_name(InstMode mode)
{
    switch (mode) {
    case MODE_INSTANTIATED: return "instantiated";
    case MODE_INIT: return "initialization mode";
    case MODE_STEP_COMPLETE: return "step complete";
    case MODE_STEP_FAILED: return "step failed";
    case MODE_EVENT: return "event mode";
    case MODE_CONTINUOUS: return "continuous-time mode";
    case MODE_TERMINATED: return "terminated";
    default: return "unknown";
    }
}

/* Whether a variable may be set now; logs why not. */
static int settable(Instance *c, const char *fn, const VarInfo *v)
{
    if (v->causality == VC_OUTPUT || v->causality == VC_LOCAL) {
        LOG_ERR(c, "%s: %s is %s and cannot be set", fn, v->name,
                v->causality == VC_OUTPUT ? "an output" : "computed by the FMU (a state or a derivative: "
                                                          "fmi2SetContinuousStates sets the states)");
        return 0;
    }
    if (v->causality == VC_PARAMETER && !(c->s.mode & (MODE_INSTANTIATED | MODE_INIT))) {
        LOG_ERR(c, "%s: parameter %s has variability fixed: it can be set only before the initialization mode "
                   "ends (mode is '%s')", fn, v->name, inst_mode_name((InstMode)c->s.mode));
        return 0;
    }
    if (v->causality == VC_INPUT && (c->s.mode & MODE_TERMINATED)) {
        LOG_ERR(c, "%s: input %s cannot be set in mode '%s'", fn, v->name, inst_mode_name((InstMode)c->s.mode));
        return 0;
    }
    return 1;
}

/* Stores one value whose checks have passed. */
static void store(Instance *c, const VarInfo *v, double value)
{
    char *addr = core_var_address(&c->s, v);
    if (v->type == VT_REAL) *(double *)addr = value;
    else *(int *)addr = (int)value;
    if (v->causality == VC_PARAMETER) c->model_valid = 0;
    c->s.outputs_dirty = 1;
    c->s.stale_warned = 0;
    if (v->causality != VC_INPUT) return;
    const int restarts = model_input_starts_trajectory(v->vr);
    if (c->s.kind == KIND_CO_SIMULATION) {
        /* a new position, velocity or acceleration starts a new trajectory at
         * the current time; a held input (the voltage) does not move it */
        if (restarts) c->s.tau_out = 0.0;
    } else if ((c->s.mode & MODE_RUNNING) && !restarts) {
        /* Model Exchange: a held input takes effect at once, on the same trajectory */
        *(double *)((char *)&c->s.traj.in + v->offset) = value;
    } else {
        /* the inputs' trajectory starts again now */
        c->s.traj = (ModelTrajectory){c->s.time, c->s.inputs};
    }
}

/* Model Exchange, inputs set in continuous time.  A master may set them one
 * at a time (fmusim), so they are judged together, when the model is next
 * evaluated or the time moves (core_me_settle_inputs, model_exchange.c),
 * against the trajectory before the first of them was set. */
void core_me_inputs_set(DynState *s, const ModelTrajectory *before)
{
    if (s->inputs_pending) return;
    s->inputs_pending = 1;
    s->pending_from = *before;
}

InstStatus inst_set_real(Instance *c, const char *fn, const unsigned vr[], size_t n, const double value[])
{
    const ModelTrajectory before = c->s.traj;
    /* all or nothing: check every entry before storing any; the entries
     * found are kept for the store (a master sets a few inputs per step) */
    enum { KEPT = 16 };
    const VarInfo *found[KEPT];
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = core_lookup(c, fn, vr[i], VT_REAL);
        if (!v || !settable(c, fn, v)) return INST_ERROR;
        if (v->causality == VC_PARAMETER && var_range_check(v->range, v->name, value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
            return INST_ERROR;
        }
        if (i < KEPT) found[i] = v;
    }
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = i < KEPT ? found[i] : core_find_var(vr[i]);
        store(c, v, value[i]);
        if (v->causality == VC_INPUT && !isfinite(value[i])) {
            LOG_WARN(c, "%s: input %s = %g is not finite: a step will refuse it", fn, v->name, value[i]);
            status = INST_WARNING;
        }
    }
    if (c->s.kind == KIND_MODEL_EXCHANGE && c->s.mode == MODE_CONTINUOUS) core_me_inputs_set(&c->s, &before);
    return status;
}

static InstStatus set_int_like(Instance *c, const char *fn, VarType type, const unsigned vr[], size_t n,
                               const int value[])
{
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = core_lookup(c, fn, vr[i], type);
        if (!v || !settable(c, fn, v)) return INST_ERROR;
        if (var_range_check(v->range, v->name, (double)value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
            return INST_ERROR;
        }
    }
    for (size_t i = 0; i < n; ++i) store(c, core_find_var(vr[i]), (double)value[i]);
    return INST_OK;
}

InstStatus inst_set_int(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[])
{
    return set_int_like(c, fn, VT_INTEGER, vr, n, value);
}

InstStatus inst_set_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[])
{
    return set_int_like(c, fn, VT_BOOLEAN, vr, n, value);
}
