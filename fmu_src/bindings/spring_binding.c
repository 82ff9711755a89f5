/* The LoadSpringDamper FMU's model hooks (model_api.h): a force element
 * with its inputs held from the instant they are set.  Its one state, the
 * work done on the platform, grows at F v.  Every other hook is
 * model_defaults.h's. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model_api.h"

#include "dea_model.h" /* DEA_MAGNITUDE_LIMIT: the same bound on every quantity */

static double force(const Model *m, const ModelInputs *in) { return m->F0 - m->k * (in->x - m->x0) - m->c * in->v; }

int model_build(const ModelParams *p, Model *m, char *msg, size_t len)
{
    (void)msg, (void)len;
    *m = *p;
    return 0;
}

int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len)
{
    if (!isfinite(in->x)) return snprintf(msg, len, "input x = %g m is not finite", in->x), -1;
    if (!isfinite(in->v)) return snprintf(msg, len, "input v = %g m/s is not finite", in->v), -1;
    const double F = force(m, in);
    if (!(fabs(F) <= DEA_MAGNITUDE_LIMIT && fabs(F * in->v) <= DEA_MAGNITUDE_LIMIT))
        return snprintf(msg, len, "inputs x = %s m, v = %s m/s: the force or its power exceeds 2^1000", TXT_NUM(in->x),
                        TXT_NUM(in->v)), -1;
    return 0;
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    (void)m, (void)in;
    y[SP_W] = 0.0;
    ref->none = 0;
}

void model_nominals(const Model *m, double nominal[MODEL_NSTATES])
{
    (void)m;
    nominal[SP_W] = 1e-3; /* a millijoule: a newton over a millimetre */
}

void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot)
{
    (void)t, (void)ref, (void)y;
    ydot[SP_W] = force(m, &tr->in) * tr->in.v;
}

void model_rates_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                          const double *y, double J[MODEL_NSTATES][MODEL_NSTATES],
                          double Jin[MODEL_NSTATES][MODEL_NINPUTS])
{
    (void)t, (void)ref, (void)y;
    const double F = force(m, &tr->in), v = tr->in.v;
    J[SP_W][SP_W] = 0.0;
    Jin[SP_W][SIN_X] = -m->k * v;
    Jin[SP_W][SIN_V] = F - m->c * v;
}

void model_outputs(const Model *m, const ModelTrajectory *tr, double t, const ModelInputs *now_inputs,
                   const ModelReference *ref, const double *y, ModelOutputs *out)
{
    (void)t, (void)ref;
    const ModelInputs *in = now_inputs ? now_inputs : &tr->in;
    out->F = force(m, in);
    out->P = out->F * in->v;
    out->W = y[SP_W];
}

void model_outputs_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, ModelOutputPartials *d)
{
    (void)t, (void)ref, (void)y;
    memset(d, 0, sizeof *d);
    const double F = force(m, &tr->in), v = tr->in.v;
    d->by_input[SIN_X].F = -m->k;
    d->by_input[SIN_V].F = -m->c;
    d->by_input[SIN_X].P = -m->k * v;
    d->by_input[SIN_V].P = F - m->c * v;
    d->by_state[SP_W].W = 1.0;
}

#define MODEL_HAS_SCALES
void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    (void)y;
    /* the work of the force over a millimetre */
    scale[SP_W] = fmax(1e-3 * fabs(force(m, in)), 1e-9);
}

#include "model_defaults.h"
