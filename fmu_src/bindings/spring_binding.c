/* The LoadSpringDamper FMU's model hooks (model_api.h): a force element
 * with its inputs held from the instant they are set.  Its one state, the
 * work done on the platform, grows at F v. */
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

ModelInputs model_inputs_at(const ModelTrajectory *tr, double t)
{
    (void)t;
    return tr->in;
}

int model_inputs_continue(const ModelTrajectory *tr, double t, const ModelInputs *given, double tick)
{
    (void)t, (void)tick;
    /* both inputs are held: the same up to rounding, as every binding judges them */
    return model_same_up_to_rounding(given->x, tr->in.x) && model_same_up_to_rounding(given->v, tr->in.v);
}

int model_input_starts_trajectory(unsigned vr)
{
    (void)vr;
    return 0;
}

void model_inputs_as_set(ModelInputs *at, const ModelInputs *set) { *at = *set; }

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

int model_check_interval(const Model *m, const ModelTrajectory *tr, double t_from, double t_to, char *msg, size_t len)
{
    (void)t_from, (void)t_to;
    return model_check_inputs(m, &tr->in, msg, len);
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    (void)m, (void)in;
    y[SP_W] = 0.0;
    ref->none = 0;
}

ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in)
{
    (void)in;
    return *current;
}

void model_reference_follow(ModelReference *ref, const ModelInputs *now) { (void)ref, (void)now; }
ModelReference model_physical_reference(const ModelReference *current) { return *current; }
void model_nominals(const Model *m, double nominal[MODEL_NSTATES])
{
    (void)m;
    nominal[SP_W] = 1e-3; /* a millijoule: a newton over a millimetre */
}
void model_rebase(const Model *m, double y[MODEL_NSTATES], const ModelReference *from, const ModelReference *to)
{
    (void)m, (void)y, (void)from, (void)to;
}
int model_check_reference(const Model *m, const ModelReference *ref, char *msg, size_t len)
{
    (void)m;
    if (ref->none != 0) return snprintf(msg, len, "its reference %d is not 0", ref->none), -1;
    return 0;
}

void model_solver_split(const Model *m, int *n_solved, int *n_quad)
{
    (void)m;
    *n_solved = MODEL_NSOLVED;
    *n_quad = MODEL_NSTATES - MODEL_NSOLVED;
}

void model_rhs_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double *ydot)
{
    (void)t, (void)ref, (void)y;
    ydot[SP_W] = force(m, &tr->in) * tr->in.v;
}
void model_jacobian_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                           const double *y, double *J)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y;
    J[0] = 0.0;
}
void model_quadrature_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, double *rates)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)rates; /* no quadratures */
}
void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)g; /* no roots */
}
int model_event(const Model *m, const ModelTrajectory *tr, double t, double rtol, double *y, ModelReference *ref)
{
    (void)m, (void)tr, (void)t, (void)rtol, (void)y, (void)ref;
    return 0;
}
const char *model_root_name(int i)
{
    (void)i;
    return "a root";
}

void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot)
{
    model_rhs_solved(m, tr, t, ref, y, ydot);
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
void model_hold_state(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                      const double *y, ModelOutputPartials *d)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)d;
}
void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    (void)y;
    /* the work of the force over a millimetre */
    scale[SP_W] = fmax(1e-3 * fabs(force(m, in)), 1e-9);
}
int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    (void)m, (void)o, (void)t, (void)warn, (void)ctx;
    *flags = 0;
    return 0;
}
