/* Directional derivatives of the outputs and the state derivatives. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- directional derivatives ---------------------------------------------------------- */

/* The index of an input (in table order) or a state (its derivative's
 * field), or -1. */
static int input_index(const VarInfo *v)
{
    int k = 0;
    for (size_t i = 0; i < core_nvars; ++i) {
        if (core_var_table[i].causality != VC_INPUT) continue;
        if (&core_var_table[i] == v) return k;
        ++k;
    }
    return -1;
}

static int state_index(const VarInfo *v)
{
    for (size_t i = 0; i < core_nvars; ++i)
        if (core_var_table[i].group == VG_DERIVATIVE && core_var_table[i].der == v->vr) return (int)core_var_table[i].offset;
    return -1;
}

InstStatus inst_directional_derivative(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                                       const unsigned knowns[], size_t n_knowns, const double seed[],
                                       double sensitivity[])
{
    core_me_settle_inputs(c);
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    const int me = c->s.kind == KIND_MODEL_EXCHANGE;
    /* the point: where the outputs are evaluated, the state as the model
     * sees it there */
    EvalPoint p = core_evaluation_point(&c->model, &c->s);
    const ModelTrajectory tr = p.tr;
    const double t = p.t;
    double *y = p.y;
    const ModelReference ref = p.ref;
    const ModelInputs at = model_inputs_at(&tr, t);
    if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the inputs are outside the model's domain: %s", fn, c->msg);
        return INST_ERROR;
    }
    ModelOutputPartials dout;
    double J[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    model_outputs_partials(&c->model, &tr, t, &ref, y, &dout);
    model_rates_partials(&c->model, &tr, t, &ref, y, J, Jin);
    if (!me) model_hold_state(&c->model, &tr, t, &ref, y, &dout);
    for (size_t i = 0; i < n_unknowns; ++i) {
        const VarInfo *u = core_find_var(unknowns[i]);
        const int is_output = u && u->causality == VC_OUTPUT && u->group == VG_MODEL && u->type == VT_REAL;
        const int is_derivative = u && u->group == VG_DERIVATIVE && me;
        if (!is_output && !is_derivative) {
            LOG_ERR(c, "%s: unknown %u%s%s%s is not an output%s", fn, unknowns[i], u ? " (" : "", u ? u->name : "",
                    u ? ")" : "", me ? " or a state derivative" : " of Co-Simulation");
            return INST_ERROR;
        }
        double sum = 0.0;
        for (size_t j = 0; j < n_knowns; ++j) {
            const VarInfo *k = core_find_var(knowns[j]);
            const int in = k && k->causality == VC_INPUT ? input_index(k) : -1;
            const int st = k && me ? state_index(k) : -1;
            if (in < 0 && st < 0) {
                LOG_ERR(c, "%s: known %u%s%s%s is not an input%s", fn, knowns[j], k ? " (" : "", k ? k->name : "",
                        k ? ")" : "", me ? " or a continuous state" : " of Co-Simulation");
                return INST_ERROR;
            }
            double d;
            if (is_output) {
                const ModelOutputs *col = in >= 0 ? &dout.by_input[in] : &dout.by_state[st];
                d = *(const double *)((const char *)col + u->offset);
            } else {
                d = in >= 0 ? Jin[u->offset][in] : J[u->offset][st];
            }
            sum += d * seed[j];
        }
        if (!isfinite(sum)) {
            /* never a non-finite value behind OK: the partial overflows here */
            LOG_ERR(c, "%s: d %s = %g is not finite at t = %s s: the model's partials overflow there, outside its "
                       "domain",
                    fn, u->name, sum, TXT_NUM(c->s.time));
            return INST_ERROR;
        }
        sensitivity[i] = sum;
    }
    return INST_OK;
}
