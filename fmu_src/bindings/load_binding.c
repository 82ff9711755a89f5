/* The ConstantForceDEA_Load FMU's model hooks (model_api.h): the inputs
 * V_B and F_ext are held from the instant they are set; the platform's
 * motion is the model's own (load_model.c). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model_api.h"

#include "dea_domain.h"

int model_build(const ModelParams *p, Model *m, char *msg, size_t len) { return load_model_build(p, m, msg, len); }

ModelInputs model_inputs_at(const ModelTrajectory *tr, double t)
{
    (void)t; /* held */
    return tr->in;
}

int model_inputs_continue(const ModelTrajectory *tr, double t, const ModelInputs *given, double tick)
{
    (void)t, (void)tick;
    return model_same_up_to_rounding(given->V_B, tr->in.V_B) && model_same_up_to_rounding(given->F_ext, tr->in.F_ext);
}

/* Both inputs are held: setting one takes effect on the running state. */
int model_input_starts_trajectory(unsigned vr)
{
    (void)vr;
    return 0;
}

void model_inputs_as_set(ModelInputs *at, const ModelInputs *set) { *at = *set; }

int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len)
{
    if (!isfinite(in->V_B)) return snprintf(msg, len, "input V_B = %g V is not finite", in->V_B), -1;
    if (!(fabs(in->F_ext) <= DEA_MAGNITUDE_LIMIT))
        return snprintf(msg, len, "input F_ext = %g N is out of range: allowed range is [-2^1000, 2^1000] N", in->F_ext),
               -1;
    return dea_voltage_check(&m->film, in->V_B, m->x_max, "with the platform up to stop.x_max =", msg, len);
}

int model_check_interval(const Model *m, const ModelTrajectory *tr, double t_from, double t_to, char *msg, size_t len)
{
    /* the platform's motion is the model's: the stops keep it in the domain */
    (void)t_from, (void)t_to;
    return model_check_inputs(m, &tr->in, msg, len);
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    load_initial_state(m, in, y, ref);
}

ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in)
{
    /* the deficit refers to the voltage set; the contact stays what it is */
    return (LoadRef){in->V_B, current->contact};
}

void model_reference_follow(ModelReference *ref, const ModelInputs *now) { (void)ref, (void)now; }

ModelReference model_physical_reference(const ModelReference *current)
{
    return (LoadRef){0.0, current->contact}; /* u is the charge when V_ref = 0 */
}

void model_nominals(const Model *m, double nominal[MODEL_NSTATES]) { load_state_nominals(m, nominal); }

void model_rebase(const Model *m, double y[MODEL_NSTATES], const ModelReference *from, const ModelReference *to)
{
    /* the charge is kept: u changes by k C(x) (V_from - V_to) at the
     * platform's own x */
    const DeaChargeRef a = {y[LS_X], from->V_ref}, b = {y[LS_X], to->V_ref};
    double yd[DEA_NSTATES] = {0};
    yd[ST_U] = y[LS_U];
    dea_rebase_charge(&m->film, yd, &a, &b);
    y[LS_U] = yd[ST_U];
}

int model_check_reference(const Model *m, const ModelReference *ref, char *msg, size_t len)
{
    (void)m;
    if (!isfinite(ref->V_ref))
        return snprintf(msg, len, "the voltage its charge refers to, %g V, is not finite", ref->V_ref), -1;
    if (ref->contact < CONTACT_NONE || ref->contact > CONTACT_CLAMPED)
        return snprintf(msg, len, "its contact %d is not one of free, at stop.x_min, at stop.x_max, clamped",
                        ref->contact), -1;
    return 0;
}

void model_solver_split(const Model *m, int *n_solved, int *n_quad) { load_solved_states(m, n_solved, n_quad); }

/* The solver's state (its first n_solved entries) as a whole state, the
 * quadratures at 0 (no rate depends on them). */
static int solved_view(const Model *m, const double *y, double full[MODEL_NSTATES])
{
    int n_solved, n_quad;
    load_solved_states(m, &n_solved, &n_quad);
    /* copies of constant sizes (inlined): the seed's film, or every state */
    memset(full, 0, sizeof(double) * MODEL_NSTATES);
    if (n_solved == LOAD_NSOLVED) memcpy(full, y, sizeof(double) * LOAD_NSOLVED);
    else memcpy(full, y, sizeof(double) * MODEL_NSTATES);
    return n_solved;
}

void model_rhs_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double *ydot)
{
    (void)t;
    double full[MODEL_NSTATES], rates[MODEL_NSTATES];
    const int n = solved_view(m, y, full);
    load_rates(m, &tr->in, ref, full, rates);
    for (int i = 0; i < n; ++i) ydot[i] = rates[i];
}

void model_jacobian_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                           const double *y, double *J)
{
    (void)t;
    double full[MODEL_NSTATES];
    const int n = solved_view(m, y, full);
    double Jf[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    load_rates_partials(m, &tr->in, ref, full, Jf, Jin);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) J[i * n + j] = Jf[i][j];
}

void model_quadrature_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, double *rates)
{
    (void)t;
    double full[MODEL_NSTATES], all[MODEL_NSTATES];
    const int n = solved_view(m, y, full);
    load_rates(m, &tr->in, ref, full, all);
    memcpy(rates, all + n, sizeof(double) * LOAD_NQUAD);
}

void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g)
{
    (void)t;
    double full[MODEL_NSTATES];
    solved_view(m, y, full);
    load_roots(m, &tr->in, ref, full, g);
}

/* The position tolerance of a run: the relative tolerance of the
 * position's scale (a bounce lower than it ends in contact). */
static double position_tolerance(const Model *m, const ModelInputs *in, const ModelReference *ref, const double *y,
                                 double rtol)
{
    double scale[MODEL_NSTATES];
    load_state_scales(m, in, ref, y, scale);
    return rtol * scale[LS_X];
}

int model_event(const Model *m, const ModelTrajectory *tr, double t, double rtol, double *y, ModelReference *ref)
{
    (void)t;
    return load_event(m, &tr->in, position_tolerance(m, &tr->in, ref, y, rtol), y, ref);
}

const char *model_root_name(int i)
{
    static const char *const names[MODEL_NROOTS] = {
        "the platform reaches stop.x_min or leaves it",
        "the platform reaches stop.x_max or leaves it",
        "the film force F_f crosses 0 (the membrane loses or regains tension)",
        "the electric field crosses film.E_breakdown",
    };
    return i >= 0 && i < MODEL_NROOTS ? names[i] : "a root";
}

void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot)
{
    (void)t;
    load_rates(m, &tr->in, ref, y, ydot);
}

void model_rates_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                          const double *y, double J[MODEL_NSTATES][MODEL_NSTATES],
                          double Jin[MODEL_NSTATES][MODEL_NINPUTS])
{
    (void)t;
    load_rates_partials(m, &tr->in, ref, y, J, Jin);
}

void model_outputs(const Model *m, const ModelTrajectory *tr, double t, const ModelInputs *now_inputs,
                   const ModelReference *ref, const double *y, ModelOutputs *out)
{
    (void)t;
    load_outputs(m, now_inputs ? now_inputs : &tr->in, ref, y, out);
}

void model_outputs_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, ModelOutputPartials *d)
{
    (void)t;
    load_outputs_partials(m, &tr->in, ref, y, d);
}

void model_hold_state(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                      const double *y, ModelOutputPartials *d)
{
    /* Co-Simulation holds the solver's states, which are the model's:
     * the partials by the inputs are already those */
    (void)m, (void)tr, (void)t, (void)ref, (void)y, (void)d;
}

void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    const LoadRef free_ref = {in->V_B, CONTACT_NONE};
    load_state_scales(m, in, &free_ref, y, scale);
}

int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    return dea_warnings(&m->film, &o->film, flags, t, warn, ctx);
}
