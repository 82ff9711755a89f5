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

int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len)
{
    if (!isfinite(in->V_B)) return snprintf(msg, len, "input V_B = %g V is not finite", in->V_B), -1;
    if (!(fabs(in->F_ext) <= DEA_MAGNITUDE_LIMIT))
        return snprintf(msg, len, "input F_ext = %g N is out of range: allowed range is [-2^1000, 2^1000] N", in->F_ext),
               -1;
    return dea_voltage_check(&m->film, in->V_B, m->x_max, "with the platform up to stop.x_max =", msg, len);
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    load_initial_state(m, in, y, ref);
}

#define MODEL_HAS_REFERENCE_AT
ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in)
{
    /* the deficit refers to the voltage set; the contact stays what it is */
    return (LoadRef){in->V_B, current->contact};
}

#define MODEL_HAS_PHYSICAL_REFERENCE
ModelReference model_physical_reference(const ModelReference *current)
{
    return (LoadRef){0.0, current->contact}; /* u is the charge when V_ref = 0 */
}

void model_nominals(const Model *m, double nominal[MODEL_NSTATES]) { load_state_nominals(m, nominal); }

#define MODEL_HAS_ME_OFFSETS
void model_me_offsets(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double offset[MODEL_NSTATES], double limit[MODEL_NSTATES])
{
    (void)tr, (void)t, (void)ref;
    load_state_offsets(m, y, offset, limit);
}

#define MODEL_HAS_REBASE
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

#define MODEL_HAS_CHECK_REFERENCE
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

#define MODEL_HAS_SOLVER_SPLIT
void model_solver_split(const Model *m, int *n_solved, int *n_quad) { load_solved_states(m, n_solved, n_quad); }

#define MODEL_HAS_ROOTS
void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g)
{
    (void)t;
    double whole[MODEL_NSTATES];
    int n_quad;
    model_whole_state(m, y, whole, &n_quad);
    load_roots(m, &tr->in, ref, whole, g);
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

#define MODEL_HAS_EVENT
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

#define MODEL_HAS_SCALES
void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    const LoadRef free_ref = {in->V_B, CONTACT_NONE};
    load_state_scales(m, in, &free_ref, y, scale);
}

#define MODEL_HAS_WARNINGS
int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    return dea_warnings(&m->film, &o->film, flags, t, warn, ctx);
}

#include "model_defaults.h"
