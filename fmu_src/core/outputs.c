/* The outputs of a state and the point they are evaluated at; the model's warnings. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- outputs ---------------------------------------------------------------------- */

/* The trajectory and the instant the outputs of a state are evaluated at. */
ModelTrajectory core_output_trajectory(const DynState *s, double *t)
{
    if (s->kind == KIND_MODEL_EXCHANGE && (s->mode & MODE_RUNNING)) {
        *t = s->time;
        return s->traj;
    }
    if ((s->mode & MODE_CS_RUNNING) && s->tau_out > 0.0) {
        *t = s->traj.t0 + s->tau_out;
        return s->traj;
    }
    *t = 0.0;
    return (ModelTrajectory){0.0, s->inputs};
}

/* Model Exchange's state is the physical state (model_physical_reference)
 * less the offsets taken at the last event: it depends on no input, so
 * inputs set at any instant are used as they are and nothing is ever
 * re-expressed; the reference only follows the inputs (the position the
 * capacitance is evaluated at). */
static ModelReference me_reference(const DynState *s)
{
    const ModelInputs now = model_inputs_at(&s->traj, s->time);
    ModelReference ref = s->ref;
    model_reference_follow(&ref, &now);
    return ref;
}

static void me_view(const DynState *s, double y[MODEL_NSTATES], ModelReference *ref)
{
    for (int i = 0; i < MODEL_NSTATES; ++i) y[i] = s->y[i] + s->me_offset[i];
    *ref = me_reference(s);
}

void core_me_measure(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                     const double y[MODEL_NSTATES], double offset[MODEL_NSTATES], double x[MODEL_NSTATES])
{
    double limit[MODEL_NSTATES];
    model_me_offsets(m, tr, t, ref, y, offset, limit);
    for (int i = 0; i < MODEL_NSTATES; ++i) x[i] = y[i] - offset[i];
}

void core_me_measure_from_here(const Model *m, DynState *s)
{
    const ModelReference ref = me_reference(s);
    core_me_measure(m, &s->traj, s->time, &ref, s->y, s->me_offset, s->y);
}

void core_me_states(const DynState *s, const EvalPoint *p, const Model *m, double x[MODEL_NSTATES])
{
    if (s->mode & MODE_RUNNING) {
        /* as the environment set them, bit for bit */
        memcpy(x, s->y, sizeof s->y);
        return;
    }
    double offset[MODEL_NSTATES];
    core_me_measure(m, &p->tr, p->t, &p->ref, p->y, offset, x);
}

/* The initial state at the inputs, as the interface holds it: Model
 * Exchange's in its physical form. */
void core_initial_state(const Model *m, int kind, const ModelInputs *in, double y[MODEL_NSTATES],
                          ModelReference *ref)
{
    model_initial_state(m, in, y, ref);
    if (kind == KIND_MODEL_EXCHANGE) {
        const ModelReference physical = model_physical_reference(ref);
        model_rebase(m, y, ref, &physical);
        *ref = physical;
        model_reference_follow(ref, in);
    }
}

/* The point a state is evaluated at, chosen here for every use (its
 * outputs, the locals, the directional derivatives): the trajectory and
 * instant of core_output_trajectory, and the state there with what it
 * refers to, in the interface's form.  Before initialisation, the initial
 * state at the inputs; Model Exchange, the environment's physical state, its
 * reference following the inputs (me_view); Co-Simulation, the
 * solver's state re-expressed at the point (the identity after a step, whose
 * reference is already its end's; a new reference once inputs are set). */
EvalPoint core_evaluation_point(const Model *m, const DynState *s)
{
    EvalPoint p;
    p.tr = core_output_trajectory(s, &p.t);
    if (s->mode & (MODE_INSTANTIATED | MODE_INIT)) {
        core_initial_state(m, s->kind, &s->inputs, p.y, &p.ref);
    } else if (s->kind == KIND_MODEL_EXCHANGE) {
        me_view(s, p.y, &p.ref);
    } else {
        memcpy(p.y, s->y, sizeof p.y);
        p.ref = s->ref;
        const ModelInputs at = model_inputs_at(&p.tr, p.t);
        model_reference_follow(&p.ref, &at);
        model_rebase(m, p.y, &s->ref, &p.ref);
    }
    return p;
}

/* Every field of ModelOutputs is a Real output of the model, so that the
 * finite check can scan the struct without the table. */
#define COUNT_REAL_OUTPUT(vr, name, type, caus, ...) \
    +(VAR_TYPE_##type == VT_REAL && VAR_CAUS_##caus == VC_OUTPUT ? 1 : 0)
_Static_assert(sizeof(ModelOutputs) == sizeof(double) * (0 MODEL_VARIABLES(COUNT_REAL_OUTPUT)),
               "ModelOutputs must hold the model's Real outputs and nothing else");

/* Every Real output finite, or -1 with a message that names the first one
 * that is not and where.  x * 0 is 0 for a finite x and NaN otherwise: one
 * multiply-add per output decides, the table is walked only to word the
 * message. */
static int outputs_finite(const ModelOutputs *o, const ModelInputs *at, char *msg, size_t len)
{
    const char *fields = (const char *)o; /* doubles only (the assertion above), read in place */
    double zero_if_finite = 0.0;
    for (size_t i = 0; i < sizeof(ModelOutputs) / sizeof(double); ++i)
        zero_if_finite += *(const double *)(fields + i * sizeof(double)) * 0.0;
    if (zero_if_finite == 0.0) return 0;
    for (size_t i = 0; i < core_nvars; ++i) {
        const VarInfo *v = &core_var_table[i];
        if (v->causality != VC_OUTPUT || v->group != VG_MODEL || v->type != VT_REAL) continue;
        const double value = *(const double *)((const char *)o + v->offset);
        if (isfinite(value)) continue;
        char where[256] = "";
        size_t k = 0;
        for (size_t j = 0; j < core_nvars && k + 48 < sizeof where; ++j) {
            const VarInfo *in = &core_var_table[j];
            if (in->causality != VC_INPUT || in->type != VT_REAL) continue;
            k += (size_t)snprintf(where + k, sizeof where - k, "%s%s = %s %s", k ? ", " : "", in->name,
                                  TXT_NUM(*(const double *)((const char *)at + in->offset)), in->unit);
        }
        snprintf(msg, len, "output %s = %g is not finite at %s: the computation overflows there, outside the model's "
                 "domain", v->name, value, where);
        return -1;
    }
    return 0;
}

/* The outputs of state s (its mode, inputs, state and trajectory), with the
 * model already built; before initialisation they show the initial state at
 * the inputs.  Returns 0, or -1 with msg (inputs outside the domain, or an
 * output that would not be finite).  inputs_checked: the caller has checked
 * the inputs at the point already (a step checks its whole interval). */
int core_compute_outputs_checked(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters,
                                   int inputs_checked, char *msg, size_t len)
{
    double t;
    const ModelTrajectory tr = core_output_trajectory(s, &t);
    /* the inputs at the point, V_B as set (a new voltage does not move the
     * platform), the velocity as set (it only has to be finite) */
    ModelInputs at = model_inputs_at(&tr, t);
    model_inputs_as_set(&at, &s->inputs);
    if (!inputs_checked && model_check_inputs(&c->model, &at, msg, len) != 0) return -1;
    const EvalPoint p = core_evaluation_point(&c->model, s);
    /* out receives the outputs only if they are finite: when it is the
     * state's own (the outputs kept on failure) they are computed aside */
    ModelOutputs aside;
    ModelOutputs *o = out == &s->outputs ? &aside : out;
    model_outputs(&c->model, &p.tr, p.t, &s->inputs, &p.ref, p.y, o);
    if (outputs_finite(o, &at, msg, len) != 0) return -1;
    if (o != out) *out = *o;
    if (c->solver) {
        const SolverStats st = solver_stats(c->solver);
        *counters = (SolverCounters){(int)st.steps, (int)st.rhs_evals, (int)st.jac_evals, (int)st.restarts};
    }
    return 0;
}

int core_compute_outputs(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters, char *msg,
                           size_t len)
{
    return core_compute_outputs_checked(c, s, out, counters, 0, msg, len);
}

/* Brings the outputs up to date, the model built and Model Exchange's
 * inputs settled (core_refresh_outputs, at the API's entry).  Returns
 * INST_OK, or INST_WARNING (inputs outside the domain, or outputs that
 * would not be finite: the outputs keep their last values rather than turn
 * NaN, and the message says why). */
InstStatus core_update_outputs(Instance *c, const char *fn)
{
    if (!c->s.outputs_dirty) return INST_OK;
    if (core_compute_outputs(c, &c->s, &c->s.outputs, &c->s.counters, c->msg, sizeof c->msg) != 0) {
        if (!c->s.stale_warned) LOG_WARN(c, "%s: outputs not updated: %s", fn, c->msg);
        c->s.stale_warned = 1;
        return INST_WARNING;
    }
    c->s.outputs_dirty = 0;
    return INST_OK;
}

static void warn_sink(void *ctx, const char *text)
{
    Instance *c = ctx;
    LOG_WARN(c, "%s", text);
}

/* One warning per crossing of the model's limits (breakdown, lost tension). */
InstStatus core_check_warnings(Instance *c, double t)
{
    return model_warnings(&c->model, &c->s.outputs, &c->s.warn_flags, t, warn_sink, c) ? INST_WARNING : INST_OK;
}
