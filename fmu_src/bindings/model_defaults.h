/* The hooks of model_api.h that a binding need not write.  A binding
 * defines the hooks its model needs, says so for each optional one with
 * MODEL_HAS_<HOOK> (for instance MODEL_HAS_ROOTS before model_roots), and
 * includes this file at its end: it defines every optional hook the binding
 * did not.  Every model defines model_build, model_check_inputs,
 * model_initial_state, model_nominals, model_rates, model_rates_partials,
 * model_outputs and model_outputs_partials.
 *
 * The defaults describe the simplest model: its inputs held from the
 * instant they are set, a state that refers to nothing, the first
 * MODEL_NSOLVED states solved by CVODE in Co-Simulation and the rest
 * quadratures, the solved states' rates, Jacobian and quadratures taken
 * from model_rates and model_rates_partials, no roots, no events, no
 * warnings, and its nominals as the states' natural scales. */
#ifndef MODEL_DEFAULTS_H
#define MODEL_DEFAULTS_H

#include <string.h>

#include "model_api.h"

#ifndef MODEL_HAS_INPUTS_AT
ModelInputs model_inputs_at(const ModelTrajectory *tr, double t)
{
    (void)t; /* held */
    return tr->in;
}
#endif

#ifndef MODEL_HAS_INPUTS_CONTINUE
/* Held inputs continue when each is the same up to rounding. */
int model_inputs_continue(const ModelTrajectory *tr, double t, const ModelInputs *given, double tick)
{
    _Static_assert(sizeof(ModelInputs) % sizeof(double) == 0, "the default compares inputs that are doubles");
    enum { N_INPUT_VALUES = sizeof(ModelInputs) / sizeof(double) };
    (void)t, (void)tick;
    double now[N_INPUT_VALUES], set[N_INPUT_VALUES];
    memcpy(now, &tr->in, sizeof now);
    memcpy(set, given, sizeof set);
    for (int i = 0; i < N_INPUT_VALUES; ++i)
        if (!model_same_up_to_rounding(set[i], now[i])) return 0;
    return 1;
}
#endif

#ifndef MODEL_HAS_INPUT_STARTS_TRAJECTORY
int model_input_starts_trajectory(unsigned vr)
{
    (void)vr; /* held inputs take effect on the running state */
    return 0;
}
#endif

#ifndef MODEL_HAS_INPUTS_AS_SET
void model_inputs_as_set(ModelInputs *at, const ModelInputs *set) { *at = *set; }
#endif

#ifndef MODEL_HAS_CHECK_INTERVAL
/* Held inputs are what they are over the whole interval. */
int model_check_interval(const Model *m, const ModelTrajectory *tr, double t_from, double t_to, char *msg, size_t len)
{
    (void)t_from, (void)t_to;
    return model_check_inputs(m, &tr->in, msg, len);
}
#endif

#ifndef MODEL_HAS_REFERENCE_AT
ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in)
{
    (void)in;
    return *current;
}
#endif

#ifndef MODEL_HAS_REFERENCE_FOLLOW
void model_reference_follow(ModelReference *ref, const ModelInputs *now) { (void)ref, (void)now; }
#endif

#ifndef MODEL_HAS_PHYSICAL_REFERENCE
ModelReference model_physical_reference(const ModelReference *current) { return *current; }
#endif

#ifndef MODEL_HAS_REBASE
/* A state that refers to nothing is the same under every reference. */
void model_rebase(const Model *m, double y[MODEL_NSTATES], const ModelReference *from, const ModelReference *to)
{
    (void)m, (void)y, (void)from, (void)to;
}
#endif

#ifndef MODEL_HAS_CHECK_REFERENCE
int model_check_reference(const Model *m, const ModelReference *ref, char *msg, size_t len)
{
    (void)m, (void)ref, (void)msg, (void)len;
    return 0;
}
#endif

#ifndef MODEL_HAS_SOLVER_SPLIT
void model_solver_split(const Model *m, int *n_solved, int *n_quad)
{
    (void)m;
    *n_solved = MODEL_NSOLVED;
    *n_quad = MODEL_NQUAD;
}
#endif

#ifndef MODEL_HAS_RHS_SOLVED
void model_rhs_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double *ydot)
{
    double whole[MODEL_NSTATES], rates[MODEL_NSTATES];
    int n_quad;
    const int n = model_whole_state(m, y, whole, &n_quad);
    model_rates(m, tr, t, ref, whole, rates);
    for (int i = 0; i < n; ++i) ydot[i] = rates[i];
}
#endif

#ifndef MODEL_HAS_JACOBIAN_SOLVED
void model_jacobian_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                           const double *y, double *J)
{
    double whole[MODEL_NSTATES], Jw[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    int n_quad;
    const int n = model_whole_state(m, y, whole, &n_quad);
    model_rates_partials(m, tr, t, ref, whole, Jw, Jin);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) J[i * n + j] = Jw[i][j];
}
#endif

#ifndef MODEL_HAS_QUADRATURE_RATES
void model_quadrature_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, double *rates)
{
#if MODEL_NQUAD > 0
    double whole[MODEL_NSTATES], all[MODEL_NSTATES];
    int n_quad;
    const int n = model_whole_state(m, y, whole, &n_quad);
    model_rates(m, tr, t, ref, whole, all);
    /* a copy of constant size in the common case (inlined) */
    if (n == MODEL_NSOLVED && n_quad == MODEL_NQUAD) memcpy(rates, all + MODEL_NSOLVED, sizeof(double) * MODEL_NQUAD);
    else memcpy(rates, all + n, sizeof(double) * (size_t)n_quad);
#else
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)rates; /* every state solved: no quadratures */
#endif
}
#endif

#ifndef MODEL_HAS_ROOTS
_Static_assert(MODEL_NROOTS == 0, "a model with root functions defines model_roots and model_root_name");
void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)g; /* no roots */
}
const char *model_root_name(int i)
{
    (void)i;
    return "a root";
}
#endif

#ifndef MODEL_HAS_ME_OFFSETS
void model_me_offsets(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double offset[MODEL_NSTATES], double limit[MODEL_NSTATES])
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y;
    for (int i = 0; i < MODEL_NSTATES; ++i) offset[i] = 0.0, limit[i] = INFINITY;
}
#endif

#ifndef MODEL_HAS_FAST_MODE
int model_fast_mode(const Model *m, const ModelTrajectory *tr, double t, const double *y, SolverFastMode *mode)
{
    (void)m, (void)tr, (void)t, (void)y, (void)mode;
    return 0; /* no fast mode of its own */
}
double model_fast_rate(const Model *m, const ModelTrajectory *tr, double t)
{
    (void)m, (void)tr, (void)t;
    return 0.0;
}
#endif

#ifndef MODEL_HAS_EVENT
int model_event(const Model *m, const ModelTrajectory *tr, double t, double rtol, double *y, ModelReference *ref)
{
    (void)m, (void)tr, (void)t, (void)rtol, (void)y, (void)ref;
    return 0; /* no events of its own */
}
#endif

#ifndef MODEL_HAS_HOLD_STATE
/* Co-Simulation holds the solver's states, which are the model's: the
 * partials by the inputs are already those. */
void model_hold_state(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                      const double *y, ModelOutputPartials *d)
{
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)d;
}
#endif

#ifndef MODEL_HAS_SCALES
void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    (void)in, (void)y;
    model_nominals(m, scale);
}
#endif

#ifndef MODEL_HAS_WARNINGS
int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    (void)m, (void)o, (void)t, (void)warn, (void)ctx;
    *flags = 0;
    return 0;
}
#endif

#endif
