/* FirstOrderLag's hooks: the eight every model writes; model_defaults.h
 * gives the rest (held inputs, no reference, no roots or events). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model_api.h"

int model_build(const ModelParams *p, Model *m, char *msg, size_t len)
{
    (void)msg, (void)len; /* tau > 0 is the table's range: nothing else must hold together */
    *m = *p;
    return 0;
}

int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len)
{
    (void)m;
    if (!(fabs(in->u) <= 0x1p1000))
        return snprintf(msg, len, "input u = %g is out of range: allowed range is [-2^1000, 2^1000]", in->u), -1;
    return 0;
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    (void)in;
    y[LAG_Y] = m->y0;
    ref->none = 0;
}

void model_nominals(const Model *m, double nominal[MODEL_NSTATES])
{
    (void)m;
    nominal[LAG_Y] = 1.0;
}

void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot)
{
    (void)t, (void)ref;
    ydot[LAG_Y] = (tr->in.u - y[LAG_Y]) / m->tau;
}

void model_rates_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                          const double *y, double J[MODEL_NSTATES][MODEL_NSTATES],
                          double Jin[MODEL_NSTATES][MODEL_NINPUTS])
{
    (void)tr, (void)t, (void)ref, (void)y;
    J[LAG_Y][LAG_Y] = -1.0 / m->tau;
    Jin[LAG_Y][LAG_U] = 1.0 / m->tau;
}

void model_outputs(const Model *m, const ModelTrajectory *tr, double t, const ModelInputs *now_inputs,
                   const ModelReference *ref, const double *y, ModelOutputs *out)
{
    (void)m, (void)tr, (void)t, (void)now_inputs, (void)ref;
    out->y = y[LAG_Y];
}

void model_outputs_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, ModelOutputPartials *d)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y;
    memset(d, 0, sizeof *d);
    d->by_state[LAG_Y].y = 1.0;
}

#include "model_defaults.h"
