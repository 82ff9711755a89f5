/* The ConstantForceDEA FMU's model hooks (model_api.h): the inputs define a
 * platform trajectory x + v tau + a tau^2 / 2 from the instant they are set,
 * with V_B held; the physics is dea_model.c. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model_api.h"

#include "dea_domain.h"

static DeaTrajectory trajectory(const ModelTrajectory *tr)
{
    return (DeaTrajectory){tr->t0, tr->in.x, tr->in.v, tr->in.a, tr->in.V_B};
}

int model_build(const ModelParams *p, Model *m, char *msg, size_t len) { return dea_model_build(p, m, msg, len); }

ModelInputs model_inputs_at(const ModelTrajectory *tr, double t)
{
    const DeaTrajectory d = trajectory(tr);
    return (ModelInputs){tr->in.V_B, dea_trajectory_position(&d, t), dea_trajectory_velocity(&d, t), tr->in.a};
}

int model_inputs_continue(const ModelTrajectory *tr, double t, const ModelInputs *given, double tick)
{
    /* x and v must be the trajectory's at t, a and V_B its own, each up to
     * rounding and, for x and v, up to what the platform moves in one tick of
     * the FMU's clock (the trajectory runs on the clock, a master's profile on
     * its own times) */
    if (!(isfinite(given->x) && isfinite(given->v))) return 0; /* never "continues": the step refuses it */
    const DeaTrajectory p = trajectory(tr);
    const double tau = t - p.t0;
    const double x_now = dea_trajectory_position(&p, t), v_now = dea_trajectory_velocity(&p, t);
    const double x_mag = model_larger(fabs(x_now), fabs(p.x0) + fabs(p.v0 * tau) + fabs(0.5 * p.a0 * tau * tau));
    const double v_mag = model_larger(fabs(v_now), fabs(p.v0) + fabs(p.a0 * tau));
    return fabs(given->x - x_now) <= model_rounding(x_mag) + fabs(v_now) * tick &&
           fabs(given->v - v_now) <= model_rounding(v_mag) + fabs(p.a0) * tick &&
           model_same_up_to_rounding(given->a, p.a0) && model_same_up_to_rounding(given->V_B, p.V_B);
}

int model_input_starts_trajectory(unsigned vr) { return vr != VR_V_B; }

void model_inputs_as_set(ModelInputs *at, const ModelInputs *set)
{
    at->V_B = set->V_B;
    at->v = set->v;
}

int model_check_reference(const Model *m, const ModelReference *ref, char *msg, size_t len)
{
    if (!isfinite(ref->V_B))
        return snprintf(msg, len, "the voltage its charge refers to, %g V, is not finite", ref->V_B), -1;
    return dea_position_check(m, ref->x, "the position its charge refers to", msg, len);
}

void model_hold_state(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                      const double *y, ModelOutputPartials *d)
{
    /* the charge is held, not the deficit: u = q - k C(x) V_ref moves with x
     * by -dq/dx|_u, so every output gains d/du times that */
    (void)m, (void)tr, (void)t, (void)ref, (void)y;
    const double du_dx = -d->by_input[IN_X].q;
    const double *per_u = (const double *)&d->by_state[ST_U];
    double *per_x = (double *)&d->by_input[IN_X];
    for (size_t i = 0; i < sizeof(DeaOutputs) / sizeof(double); ++i) per_x[i] += per_u[i] * du_dx;
}

int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len)
{
    if (!isfinite(in->V_B)) return snprintf(msg, len, "input V_B = %g V is not finite", in->V_B), -1;
    if (!isfinite(in->v)) return snprintf(msg, len, "input v = %g m/s is not finite", in->v), -1;
    if (!isfinite(in->a)) return snprintf(msg, len, "input a = %g m/s2 is not finite", in->a), -1;
    if (dea_position_check(m, in->x, "input x", msg, len) != 0) return -1;
    return dea_voltage_check(m, in->V_B, in->x, "at x up to", msg, len);
}

int model_check_interval(const Model *m, const ModelTrajectory *tr, double t_from, double t_to, char *msg, size_t len)
{
    const DeaTrajectory d = trajectory(tr);
    double x_min, x_max;
    dea_trajectory_range(&d, t_from, t_to, &x_min, &x_max);
    if (dea_position_check(m, x_min, "x (smallest position within the step)", msg, len) != 0) return -1;
    if (dea_position_check(m, x_max, "x (largest position within the step)", msg, len) != 0) return -1;
    return dea_voltage_check(m, tr->in.V_B, x_max, "at x up to", msg, len);
}

void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref)
{
    dea_initial_state(m, in, y);
    *ref = (DeaChargeRef){in->x, in->V_B};
}

ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in)
{
    (void)current; /* the inputs define all of it */
    return (DeaChargeRef){in->x, in->V_B};
}

void model_reference_follow(ModelReference *ref, const ModelInputs *now) { ref->x = now->x; }

ModelReference model_physical_reference(const ModelReference *current)
{
    /* u = q - k C(x) V_ref is the charge itself when V_ref = 0, whatever x */
    return (DeaChargeRef){current->x, 0.0};
}

void model_nominals(const Model *m, double nominal[MODEL_NSTATES]) { dea_state_nominals(m, nominal); }


void model_rebase(const Model *m, double y[MODEL_NSTATES], const ModelReference *from, const ModelReference *to)
{
    dea_rebase_charge(m, y, from, to);
}

void model_me_offsets(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double offset[MODEL_NSTATES], double limit[MODEL_NSTATES])
{
    (void)tr, (void)t, (void)ref;
    dea_state_offsets(m, y, offset, limit);
}

void model_solver_split(const Model *m, int *n_solved, int *n_quad) { dea_solved_states(m, n_solved, n_quad); }

/* On a Co-Simulation step the deficit refers to the trajectory itself
 * (ref is where the step began, re-expressed by the core): the rates at the
 * trajectory's point, V_ref = V_B. */
void model_rhs_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double *ydot)
{
    (void)ref;
    const DeaTrajectory d = trajectory(tr);
    const DeaPoint p = dea_point_on(&d, t);
    if (m->all_solved) dea_rates(m, &p, y, ydot);
    else dea_solved_rates(m, &p, y, ydot);
}

void model_jacobian_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                           const double *y, double *J)
{
    (void)ref;
    const DeaTrajectory d = trajectory(tr);
    const DeaPoint p = dea_point_on(&d, t);
    double full_y[DEA_NSTATES], full[DEA_NSTATES][DEA_NSTATES];
    int n_quad;
    const int n = model_whole_state(m, y, full_y, &n_quad);
    dea_state_partials(m, &p, full_y, full);
    /* the solved block: with the seed's film the deficit and the two
     * histories, which do not couple */
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) J[i * n + j] = full[i][j];
}

void model_quadrature_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, double *rates)
{
    (void)ref;
    const DeaTrajectory d = trajectory(tr);
    const DeaPoint p = dea_point_on(&d, t);
    dea_energy_rates(m, &p, y, rates);
}

int model_fast_mode(const Model *m, const ModelTrajectory *tr, double t, const double *y, SolverFastMode *mode)
{
    const DeaTrajectory d = trajectory(tr);
    mode->index = ST_U;
    return dea_deficit_fast_mode(m, &d, t, y[ST_U], &mode->amplitude);
}

double model_fast_rate(const Model *m, const ModelTrajectory *tr, double t)
{
    const DeaTrajectory d = trajectory(tr);
    return dea_deficit_decay_rate(m, dea_trajectory_position(&d, t));
}

void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g)
{
    (void)ref;
    const DeaTrajectory d = trajectory(tr);
    const DeaPoint p = dea_point_on(&d, t);
    double whole[DEA_NSTATES];
    int n_quad;
    model_whole_state(m, y, whole, &n_quad);
    dea_roots(m, &p, whole, g);
}

int model_event(const Model *m, const ModelTrajectory *tr, double t, double rtol, double *y, ModelReference *ref)
{
    (void)m, (void)tr, (void)t, (void)rtol, (void)y, (void)ref;
    return 0; /* the position is imposed: the model has no events of its own */
}

const char *model_root_name(int i)
{
    return i == 0 ? "the film force F_f crosses 0 (the membrane loses or regains tension)"
                  : "the electric field crosses film.E_breakdown";
}

/* The point at t with the voltage the state refers to. */
static DeaPoint point(const ModelTrajectory *tr, double t, const ModelReference *ref)
{
    const DeaTrajectory d = trajectory(tr);
    DeaPoint p = dea_point_on(&d, t);
    p.V_ref = ref->V_B;
    return p;
}

void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot)
{
    const DeaPoint p = point(tr, t, ref);
    dea_rates(m, &p, y, ydot);
}

void model_rates_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                          const double *y, double J[MODEL_NSTATES][MODEL_NSTATES],
                          double Jin[MODEL_NSTATES][MODEL_NINPUTS])
{
    const DeaPoint p = point(tr, t, ref);
    dea_rates_partials(m, &p, y, J, Jin);
}

void model_outputs(const Model *m, const ModelTrajectory *tr, double t, const ModelInputs *now_inputs,
                   const ModelReference *ref, const double *y, ModelOutputs *out)
{
    const DeaTrajectory d = trajectory(tr);
    const double V_B = now_inputs ? now_inputs->V_B : tr->in.V_B;
    dea_outputs(m, dea_trajectory_position(&d, t), tr->in.a, V_B, y, ref, out);
}

void model_outputs_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, ModelOutputPartials *d)
{
    const DeaPoint p = point(tr, t, ref);
    dea_outputs_partials(m, &p, y, d);
}

void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale)
{
    dea_state_scales(m, in, y, scale);
}

int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    return dea_warnings(m, o, flags, t, warn, ctx);
}
