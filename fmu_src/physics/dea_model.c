#include "dea_model.h"

#include "dea_domain.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double dea_trajectory_position(const DeaTrajectory *tr, double t)
{
    const double tau = t - tr->t0;
    return tr->x0 + tau * (tr->v0 + 0.5 * tr->a0 * tau);
}

double dea_trajectory_velocity(const DeaTrajectory *tr, double t)
{
    return tr->v0 + tr->a0 * (t - tr->t0);
}

void dea_trajectory_range(const DeaTrajectory *tr, double t_from, double t_to, double *x_min, double *x_max)
{
    const double x_a = dea_trajectory_position(tr, t_from), x_b = dea_trajectory_position(tr, t_to);
    double lo = fmin(x_a, x_b), hi = fmax(x_a, x_b);
    if (tr->a0 != 0.0) { /* the parabola's vertex, where v vanishes inside the interval */
        const double t_v = tr->t0 - tr->v0 / tr->a0;
        if (t_v > t_from && t_v < t_to) {
            const double x_v = dea_trajectory_position(tr, t_v);
            lo = fmin(lo, x_v);
            hi = fmax(hi, x_v);
        }
    }
    *x_min = lo;
    *x_max = hi;
}

const int DEA_HISTORY_STATE[DEA_PRONY_TERMS] = {ST_H1, ST_H2, ST_H3, ST_H4};

/* The history stresses of the film's Prony branches, gathered from the
 * state (two-term films read them in place: ST_H1, ST_H2 are adjacent). */
static const double *histories(const DeaModel *m, const double *y, double h[DEA_PRONY_TERMS])
{
    if (m->prony.n <= 2) return &y[ST_H1];
    for (int i = 0; i < m->prony.n; ++i) h[i] = y[DEA_HISTORY_STATE[i]];
    return h;
}

void dea_solved_states(const DeaModel *m, int *n_solved, int *n_quad)
{
    *n_solved = m->all_solved ? DEA_NSTATES : DEA_NODE;
    *n_quad = m->all_solved ? 0 : DEA_NQUAD;
}

/* The subsystems' structs from the parameters (their checks passed). */
static void assemble(const DeaParams *p, DeaModel *m)
{
    const Deformation mode = (Deformation)p->film.deformation;
    m->geom = (FilmGeometry){p->film.x_ref, p->film.y_ref, p->film.z_ref, p->film.lambda_p,
                             VACUUM_PERMITTIVITY * p->film.eps_r, mode};
    m->cap_k = film_capacitance_exponent(&m->geom);
    m->thinning = deformation_thinning(mode);
    m->slack = p->film.slack != 0;
    m->circ = (FilmCircuit){p->elec.R_E, p->elec.R_L};
    m->ogden = dea_ogden_law(p);
    m->ogden_film = ogden_in(&m->ogden, mode, p->film.lambda_p);
    /* with branches 3 or 4 CVODE solves every state, since their histories
     * follow the energies in the state vector */
    m->prony = dea_prony_law(p);
    m->all_solved = m->prony.n > 2;
    m->frame = (FrameParams){p->frame.r_c, p->frame.r_r, p->frame.r_s0,
                             {p->frame.K1, p->frame.K2, p->frame.K3}};
    m->frame_enabled = p->frame.enabled != 0;
    m->frame_ref = frame_reference(&m->frame);
    m->relaxed_at_start = p->film.relaxed_at_start != 0;
    m->moving_mass = p->frame.m_s + p->film.m_eq;
    m->g = p->g;
    m->E_breakdown = p->film.E_breakdown;

}

int dea_model_build(const DeaParams *p, DeaModel *m, char *msg, size_t msg_len)
{
    if (dea_law_check(p, msg, msg_len) != 0) return -1;
    assemble(p, m);
    return dea_domain_build(p, m, msg, msg_len);
}

static double elastic_stress(const DeaModel *m, double x)
{
    return ogden_stress_at(&m->ogden_film, film_stretch(&m->geom, x));
}

double dea_elastic_stress(const DeaModel *m, double x) { return elastic_stress(m, x); }

static void outputs_at_stress(const DeaModel *m, double x, double a, double V_B, double sigma_e,
                              const double y[DEA_NSTATES], const DeaChargeRef *ref, DeaOutputs *o);

void dea_initial_state(const DeaModel *m, const DeaInputs *in, double y[DEA_NSTATES])
{
    /* the electrical steady state is a zero charge deficit */
    for (int i = 0; i < DEA_NSTATES; ++i) y[i] = 0.0;
    if (!m->relaxed_at_start) return;
    double h[DEA_PRONY_TERMS];
    qlv_relaxed_history(&m->prony, elastic_stress(m, in->x), h);
    for (int i = 0; i < m->prony.n; ++i) y[DEA_HISTORY_STATE[i]] = h[i];
}

double dea_charge(const DeaModel *m, const double y[DEA_NSTATES], const DeaChargeRef *ref)
{
    return film_charge_from_deficit(&m->circ, y[ST_U], film_capacitance(&m->geom, ref->x), ref->V_B);
}

void dea_rebase_charge(const DeaModel *m, double y[DEA_NSTATES], const DeaChargeRef *from,
                       const DeaChargeRef *to)
{
    if (from->x == to->x && from->V_B == to->V_B) return;
    const double q = dea_charge(m, y, from);
    y[ST_U] = q - film_divider(&m->circ) * film_capacitance(&m->geom, to->x) * to->V_B;
}

void dea_outputs(const DeaModel *m, double x, double a, double V_B, const double y[DEA_NSTATES],
                 const DeaChargeRef *ref, DeaOutputs *o)
{
    outputs_at_stress(m, x, a, V_B, elastic_stress(m, x), y, ref, o);
}

/* dea_outputs with the elastic stress sigma_e(x) of eq. (13) given. */
static void outputs_at_stress(const DeaModel *m, double x, double a, double V_B, double sigma_e,
                              const double y[DEA_NSTATES], const DeaChargeRef *ref, DeaOutputs *o)
{
    const double lambda = film_stretch(&m->geom, x);
    const double C_ref = film_capacitance(&m->geom, ref->x);
    o->lambda = lambda;
    o->z = film_thickness(&m->geom, x);
    o->C_DE = film_capacitance(&m->geom, x);
    o->q = film_charge_from_deficit(&m->circ, y[ST_U], C_ref, ref->V_B);
    o->V_DE = o->q / o->C_DE;
    o->i_B = film_deficit_current(&m->circ, o->C_DE, V_B, y[ST_U], C_ref, ref->V_B);
    o->E_field = o->V_DE / o->z;
    o->P_B = V_B * o->i_B;
    o->W_es = film_electrostatic_energy(o->C_DE, o->q);

    double h[DEA_PRONY_TERMS];
    o->sigma_ve = qlv_stress(&m->prony, sigma_e, histories(m, y, h));
    o->F_ve = qlv_force(m->geom.z_ref, m->geom.y_ref, lambda, o->sigma_ve);
    o->F_em = film_maxwell_force(&m->geom, o->q, x);
    o->F_f = o->F_ve + o->F_em;
    /* a slack membrane (a specimen that carries no compression) pulls with
     * nothing; F_ve and F_em stay those of the flat film */
    if (m->slack && !(o->F_f > 0.0)) o->F_f = 0.0;

    if (m->frame_enabled) {
        const FrameState fs = frame_state(&m->frame, &m->frame_ref, x);
        o->F_s = frame_force(&fs, m->moving_mass, a, m->g);
        o->U_s = fs.energy;
        o->theta_c = fs.k.theta_c;
        o->theta_r = fs.k.theta_r;
    } else {
        o->F_s = o->U_s = o->theta_c = o->theta_r = 0.0;
    }
    o->F_a = o->F_f + o->F_s;

    o->E_B = y[ST_EB];
    o->E_RE = y[ST_ERE];
    o->E_RL = y[ST_ERL];
    o->W_em = y[ST_WEM];
}

void dea_state_scales(const DeaModel *m, const DeaInputs *in, const double y[DEA_NSTATES],
                      double scale[DEA_NSTATES])
{
    /* charge: the film's capacitance at the current length times the larger
     * of the source voltage and 1 V, so that the tolerance follows C_DE from
     * 0.1 nF to 1 uF.  While the film moves, the deficit is smaller than the
     * charge by about 2 tau_RC v / x (eq. 4): tau_RC over the time a stroke
     * takes, 100 s at the slowest.  That is its natural size, so that the
     * source current it carries is resolved to the relative tolerance. */
    const double C = film_capacitance(&m->geom, in->x);
    const double V = fmax(1.0, fabs(in->V_B));
    const double tau_rc = C * m->circ.R_E * film_divider(&m->circ);
    scale[ST_U] = C * V * fmin(1.0, tau_rc / 100.0); /* large deficits: rtol covers them */
    /* history stresses: the elastic stress at the current stretch, or the
     * moduli, whichever is larger, so that kPa and MPa films are alike */
    const double s = fmax(fabs(elastic_stress(m, in->x)), 1e-3 * ogden_modulus_scale(&m->ogden));
    for (int b = 0; b < DEA_PRONY_TERMS; ++b) scale[DEA_HISTORY_STATE[b]] = fmax(s, fabs(y[DEA_HISTORY_STATE[b]]));
    /* energies: the electrostatic energy scale C V^2 */
    for (int i = ST_EB; i <= ST_WEM; ++i) scale[i] = fmax(C * V * V, fabs(y[i]));
}

#define HISTORY_NOMINAL_SHARE 0.03
#define WORK_NOMINAL_SHARE 0.1
void dea_state_nominals(const DeaModel *m, double nominal[DEA_NSTATES])
{
    const FilmGeometry *g = &m->geom;
    const double E = m->E_breakdown;
    nominal[ST_U] = g->eps * E * g->x_ref * g->lambda_p * g->y_ref;
    /* the histories: Model Exchange's states are their changes since the
     * last event, up to a modulus scale (model_me_offsets), and a master's
     * absolute tolerance rtol x nominal must lie well below the stress a
     * stroke moves (the seed's 14 to 36 mm moves h1 by 11 modulus scales):
     * 3 % of the scale.  Measured in stock fmpy over the issue-28 matrix, F_f
     * up to 27 rtol of its range with the scale itself, 10.5 with 10 % and
     * 7.1 with 3 % */
    for (int b = 0; b < DEA_PRONY_TERMS; ++b)
        nominal[DEA_HISTORY_STATE[b]] = HISTORY_NOMINAL_SHARE * ogden_modulus_scale(&m->ogden);
    /* the energies: the electrostatic energy at the breakdown field in the
     * film's volume; the mechanical work a tenth of it, since it is a small
     * part of what the source delivers (0.043 J over the work cycle, against
     * 0.149 J): with the whole, W_em was 33 rtol of its range off on the
     * random drive at rtol 1e-8, with a tenth 7.5 (and a smooth sine's step
     * events at rtol 1e-6 rise from 50 to 76 of 2,000) */
    const double energy = 0.5 * g->eps * E * E * g->x_ref * g->y_ref * g->z_ref;
    for (int i = ST_EB; i <= ST_WEM; ++i) nominal[i] = energy;
    nominal[ST_WEM] = WORK_NOMINAL_SHARE * energy;
    /* a nominal must be > 0 and finite (FMI 2.0.4, 3.2.2): the magnitude
     * limit of the parameters keeps each product finite, and a degenerate
     * product falls back to 1 as the standard asks for an unknown one */
    for (int i = 0; i < DEA_NSTATES; ++i)
        if (!(isfinite(nominal[i]) && nominal[i] > 0.0)) nominal[i] = 1.0;
}

/* The physical histories are of the size of c_i sigma_e, several times the
 * force's range over a stroke, and a master weighs each step's error by
 * rtol times the state's magnitude: a 1 mm/s ramp at rtol 1e-8 in stock
 * fmpy left F_f 86 rtol of its range off a tight run.  Measured from the
 * last event, a history is as large as it has moved since, and a step
 * event comes once that is a modulus scale: about a tenth of the stress a
 * stroke moves. */
void dea_state_offsets(const DeaModel *m, const double y[DEA_NSTATES], double offset[DEA_NSTATES],
                       double limit[DEA_NSTATES])
{
    for (int i = 0; i < DEA_NSTATES; ++i) offset[i] = 0.0, limit[i] = INFINITY;
    for (int b = 0; b < DEA_PRONY_TERMS; ++b) {
        offset[DEA_HISTORY_STATE[b]] = y[DEA_HISTORY_STATE[b]];
        limit[DEA_HISTORY_STATE[b]] = ogden_modulus_scale(&m->ogden);
    }
}

/* ---- points, rates and outputs in the point form, with their partials ---- */

DeaPoint dea_point_on(const DeaTrajectory *tr, double t)
{
    return (DeaPoint){dea_trajectory_position(tr, t), dea_trajectory_velocity(tr, t), tr->a0, tr->V_B, tr->V_B};
}

/* The rates of the histories of every branch, scattered to their states
 * (0 for branches the film does not have). */
static void history_rates(const DeaModel *m, double sigma_e, const double *y, double ydot[DEA_NSTATES])
{
    if (m->prony.n <= 2) { /* the seed's film: its two states adjacent, read and written in place */
        qlv_history_rates(&m->prony, sigma_e, &y[ST_H1], &ydot[ST_H1]);
        ydot[ST_H3] = ydot[ST_H4] = 0.0;
        return;
    }
    double h[DEA_PRONY_TERMS], dh[DEA_PRONY_TERMS] = {0.0};
    qlv_history_rates(&m->prony, sigma_e, histories(m, y, h), dh);
    for (int i = 0; i < DEA_PRONY_TERMS; ++i) ydot[DEA_HISTORY_STATE[i]] = dh[i];
}

/* du/dt at a point (eq. 4, deficit form): the circuit relaxing the deficit,
 * the capacitance changing with the motion, and the drive of a V_B that
 * differs from V_ref (zero on a Co-Simulation step, where V_ref = V_B). */
static double deficit_rate(const DeaModel *m, const DeaPoint *p, double C, double u)
{
    const double dC_dt = film_capacitance_dx(&m->geom, p->x) * p->v;
    double rate = film_deficit_rate(&m->circ, C, dC_dt, u, p->V_ref);
    if (p->V_B != p->V_ref) rate += (p->V_B - p->V_ref) / m->circ.R_E;
    return rate;
}

/* d2C/dx2 from dC/dx: C = c x^k, so C'' = (k - 1) C' / x. */
static double capacitance_dx2(const DeaModel *m, double x, double dC) { return (m->cap_k - 1.0) * dC / x; }

double dea_deficit_decay_rate(const DeaModel *m, double x)
{
    return -film_charge_rate_dq(&m->circ, film_capacitance(&m->geom, x));
}

int dea_deficit_fast_mode(const DeaModel *m, const DeaTrajectory *tr, double t, double u, double *amplitude)
{
    *amplitude = 0.0;
    if (m->all_solved) return 0; /* the energies are CVODE's: their rates depend on u */
    const double x = dea_trajectory_position(tr, t), v = dea_trajectory_velocity(tr, t), a = tr->a0;
    const double lambda = dea_deficit_decay_rate(m, x);
    const double window = 60.0 / lambda;
    if (!(isfinite(lambda) && lambda > 0.0 && (fabs(v) * window + 0.5 * fabs(a) * window * window) <= 1e-2 * x))
        return 0;
    const double k = film_divider(&m->circ), V = tr->V_B;
    const double C = film_capacitance(&m->geom, x), dC = film_capacitance_dx(&m->geom, x);
    /* the drive is eq. 4's deficit rate at u = 0; its time derivative along x(t) */
    const double f = film_deficit_rate(&m->circ, C, dC * v, 0.0, V);
    const double df = -k * V * (capacitance_dx2(m, x, dC) * v * v + dC * a);
    const double dlambda = -lambda * dC * v / C;
    const double slow = f / lambda - (df / lambda - f * dlambda / (lambda * lambda)) / lambda;
    *amplitude = u - slow;
    return isfinite(*amplitude);
}

/* The energy integrals' rates: V_B i_B from the source, R_E i_B^2 in the
 * electrodes, V_DE^2 / R_L by leakage, -F_em v into mechanical work. */
static void energy_rates(const DeaModel *m, const DeaPoint *p, double C, double u, double rates[DEA_NQUAD])
{
    const double q = film_charge_from_deficit(&m->circ, u, C, p->V_ref);
    const double V_DE = q / C;
    const double i_B = film_deficit_current(&m->circ, C, p->V_B, u, C, p->V_ref);
    rates[ST_EB - DEA_NODE] = p->V_B * i_B;
    rates[ST_ERE - DEA_NODE] = m->circ.R_E * i_B * i_B;
    rates[ST_ERL - DEA_NODE] = V_DE * V_DE / m->circ.R_L;
    rates[ST_WEM - DEA_NODE] = -film_maxwell_force(&m->geom, q, p->x) * p->v;
}

void dea_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], double ydot[DEA_NSTATES])
{
    dea_rates_at_stress(m, p, elastic_stress(m, p->x), y, ydot);
}

void dea_rates_at_stress(const DeaModel *m, const DeaPoint *p, double sigma_e, const double y[DEA_NSTATES],
                         double ydot[DEA_NSTATES])
{
    const double C = film_capacitance(&m->geom, p->x);
    ydot[ST_U] = deficit_rate(m, p, C, y[ST_U]);
    history_rates(m, sigma_e, y, ydot);
    energy_rates(m, p, C, y[ST_U], &ydot[DEA_NODE]);
}

void dea_solved_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NODE], double ydot[DEA_NODE])
{
    /* a two-term film: u, h1, h2 are adjacent and CVODE's */
    ydot[ST_U] = deficit_rate(m, p, film_capacitance(&m->geom, p->x), y[ST_U]);
    qlv_history_rates(&m->prony, elastic_stress(m, p->x), &y[ST_H1], &ydot[ST_H1]);
}

void dea_energy_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NODE], double rates[DEA_NQUAD])
{
    energy_rates(m, p, film_capacitance(&m->geom, p->x), y[ST_U], rates);
}

/* The electrical quantities at a point and their derivatives with respect
 * to u (the deficit) and x, u relative to (x, V_ref). */
typedef struct {
    double C, dC, d2C;        /* capacitance and its x derivatives */
    double q, dq_dx;          /* dq/du = 1 */
    double V, dV_du, dV_dx;   /* V_DE */
    double i, di_du, di_dx;   /* i_B; di/dV_B = 1/R_E */
    double F, dF_du, dF_dx;   /* F_em */
} ElectricalPartials;

static ElectricalPartials electrical_partials(const DeaModel *m, const DeaPoint *p, double u)
{
    ElectricalPartials e;
    const FilmCircuit *c = &m->circ;
    const double k = film_divider(c);
    e.C = film_capacitance(&m->geom, p->x);
    e.dC = film_capacitance_dx(&m->geom, p->x);
    e.d2C = capacitance_dx2(m, p->x, e.dC);
    e.q = film_charge_from_deficit(c, u, e.C, p->V_ref);
    e.dq_dx = k * e.dC * p->V_ref;
    e.V = e.q / e.C;
    e.dV_du = 1.0 / e.C;
    e.dV_dx = e.dC * (k * p->V_ref - e.V) / e.C;
    e.i = film_deficit_current(c, e.C, p->V_B, u, e.C, p->V_ref);
    e.di_du = -e.dV_du / c->R_E;
    e.di_dx = -e.dV_dx / c->R_E;
    /* F_em = -q^2 / (C x) (eq. 7): the coefficient first, as in the value */
    const double per_q2 = film_maxwell_force(&m->geom, 1.0, p->x); /* -1/(C x) */
    e.F = film_maxwell_force(&m->geom, e.q, p->x);
    e.dF_du = 2.0 * per_q2 * e.q;
    e.dF_dx = 2.0 * per_q2 * e.q * e.dq_dx - (m->cap_k + 1.0) * e.F / p->x; /* F ~ q^2 x^-(k+1) */
    return e;
}

/* d ydot / d y: the deficit's own rate, the histories' decays, and the
 * energy rates by the deficit (the only state any rate depends on besides
 * its own). */
static void state_partials(const DeaModel *m, const DeaPoint *p, const ElectricalPartials *e,
                           double J[DEA_NSTATES][DEA_NSTATES])
{
    const FilmCircuit *c = &m->circ;
    for (int i = 0; i < DEA_NSTATES; ++i)
        for (int j = 0; j < DEA_NSTATES; ++j) J[i][j] = 0.0;
    J[ST_U][ST_U] = film_charge_rate_dq(c, e->C);
    for (int b = 0; b < m->prony.n; ++b) J[DEA_HISTORY_STATE[b]][DEA_HISTORY_STATE[b]] = -m->prony.nu[b];
    J[ST_EB][ST_U] = p->V_B * e->di_du;
    J[ST_ERE][ST_U] = 2.0 * c->R_E * e->i * e->di_du;
    J[ST_ERL][ST_U] = 2.0 * e->V * e->dV_du / c->R_L;
    J[ST_WEM][ST_U] = -e->dF_du * p->v;
}

void dea_state_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES],
                        double J[DEA_NSTATES][DEA_NSTATES])
{
    const ElectricalPartials e = electrical_partials(m, p, y[ST_U]);
    state_partials(m, p, &e, J);
}

void dea_rates_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES],
                        double J[DEA_NSTATES][DEA_NSTATES], double Jin[DEA_NSTATES][DEA_NINPUTS])
{
    for (int i = 0; i < DEA_NSTATES; ++i)
        for (int k = 0; k < DEA_NINPUTS; ++k) Jin[i][k] = 0.0;
    const FilmCircuit *c = &m->circ;
    const ElectricalPartials e = electrical_partials(m, p, y[ST_U]);
    state_partials(m, p, &e, J);
    const double g = 1.0 / c->R_E + 1.0 / c->R_L, k = film_divider(c);
    /* du/dt = (V_B - V_ref)/R_E - u g / C - k V_ref C' v (eq. 4, deficit form) */
    Jin[ST_U][IN_V_B] = 1.0 / c->R_E;
    Jin[ST_U][IN_X] = y[ST_U] * g * e.dC / (e.C * e.C) - k * p->V_ref * e.d2C * p->v;
    Jin[ST_U][IN_V] = -k * p->V_ref * e.dC;
    /* dh_i/dt = -nu_i (c_i sigma_e(x) + h_i) (eqs. 21-22) */
    const double lambda = film_stretch(&m->geom, p->x);
    const double dse_dx = ogden_stiffness_at(&m->ogden_film, lambda) / m->geom.x_ref;
    for (int b = 0; b < m->prony.n; ++b) {
        const int h = DEA_HISTORY_STATE[b];
        Jin[h][IN_X] = -m->prony.nu[b] * m->prony.c[b] * dse_dx;
    }
    /* the energy rates: V_B i, R_E i^2, V_DE^2 / R_L, -F_em v */
    Jin[ST_EB][IN_X] = p->V_B * e.di_dx;
    Jin[ST_EB][IN_V_B] = e.i + p->V_B / c->R_E;
    Jin[ST_ERE][IN_X] = 2.0 * c->R_E * e.i * e.di_dx;
    Jin[ST_ERE][IN_V_B] = 2.0 * e.i;
    Jin[ST_ERL][IN_X] = 2.0 * e.V * e.dV_dx / c->R_L;
    Jin[ST_WEM][IN_X] = -e.dF_dx * p->v;
    Jin[ST_WEM][IN_V] = -e.F;
}

void dea_outputs_at(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], DeaOutputs *out)
{
    dea_outputs_at_stress(m, p, elastic_stress(m, p->x), y, out);
}

void dea_outputs_at_stress(const DeaModel *m, const DeaPoint *p, double sigma_e, const double y[DEA_NSTATES],
                           DeaOutputs *out)
{
    const DeaChargeRef ref = {p->x, p->V_ref};
    outputs_at_stress(m, p->x, p->a, p->V_B, sigma_e, y, &ref, out);
}

void dea_outputs_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], DeaOutputPartials *d)
{
    memset(d, 0, sizeof *d);
    const ElectricalPartials e = electrical_partials(m, p, y[ST_U]);
    DeaOutputs *dx = &d->by_input[IN_X], *du = &d->by_state[ST_U];
    const FilmCircuit *c = &m->circ;
    const double z = film_thickness(&m->geom, p->x);
    /* geometry, eqs. (1)-(2) */
    dx->lambda = 1.0 / m->geom.x_ref;
    dx->z = -m->thinning * z / p->x;
    dx->C_DE = e.dC;
    /* the electrical subsystem */
    dx->q = e.dq_dx, du->q = 1.0;
    dx->V_DE = e.dV_dx, du->V_DE = e.dV_du;
    dx->i_B = e.di_dx, du->i_B = e.di_du, d->by_input[IN_V_B].i_B = 1.0 / c->R_E;
    dx->E_field = e.dV_dx / z + m->thinning * e.V / (z * p->x), du->E_field = e.dV_du / z;
    dx->P_B = p->V_B * e.di_dx, du->P_B = p->V_B * e.di_du, d->by_input[IN_V_B].P_B = e.i + p->V_B / c->R_E;
    dx->W_es = 0.5 * (e.dq_dx * e.V + e.q * e.dV_dx), du->W_es = e.V;
    dx->F_em = e.dF_dx, du->F_em = e.dF_du;
    /* the film, eq. (23): F_ve = z'y'/lambda (sigma_e + h1 + h2) */
    const double lambda = film_stretch(&m->geom, p->x);
    double h[DEA_PRONY_TERMS];
    const double sigma = qlv_stress(&m->prony, elastic_stress(m, p->x), histories(m, y, h));
    const double area = qlv_force(m->geom.z_ref, m->geom.y_ref, lambda, 1.0);
    const double K_e = ogden_stiffness_at(&m->ogden_film, lambda);
    dx->sigma_ve = K_e / m->geom.x_ref;
    dx->F_ve = area * (K_e - sigma / lambda) / m->geom.x_ref;
    for (int b = 0; b < m->prony.n; ++b) {
        DeaOutputs *dh = &d->by_state[DEA_HISTORY_STATE[b]];
        dh->sigma_ve = 1.0;
        dh->F_ve = dh->F_f = dh->F_a = area;
    }
    dx->F_f = dx->F_ve + dx->F_em, du->F_f = du->F_em;
    if (m->slack && !(area * sigma + e.F > 0.0)) { /* slack: F_f = 0 whatever moves */
        for (int j = 0; j < DEA_NSTATES; ++j) d->by_state[j].F_f = d->by_state[j].F_a = 0.0;
        dx->F_f = 0.0;
    }
    /* the frame, eqs. (26)-(38) */
    if (m->frame_enabled) {
        const FrameState fs = frame_state(&m->frame, &m->frame_ref, p->x);
        dx->F_s = frame_stiffness(&m->frame, &fs);
        d->by_input[IN_A].F_s = m->moving_mass;
        dx->U_s = fs.spring_force;
        dx->theta_c = fs.k.beta_c;
        dx->theta_r = fs.k.beta_r;
    }
    dx->F_a = dx->F_f + dx->F_s, du->F_a = du->F_f;
    d->by_input[IN_A].F_a = d->by_input[IN_A].F_s;
    /* the energy integrals are states themselves */
    d->by_state[ST_EB].E_B = d->by_state[ST_ERE].E_RE = d->by_state[ST_ERL].E_RL = d->by_state[ST_WEM].W_em = 1.0;
}

void dea_roots(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], double g[2])
{
    DeaOutputs o;
    dea_outputs_at(m, p, y, &o);
    g[0] = o.F_ve + o.F_em; /* the flat film's force: it crosses 0 where a slack one reaches 0 */
    g[1] = fabs(o.E_field) - m->E_breakdown;
}

int dea_warnings(const DeaModel *m, const DeaOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx)
{
    enum { OVER_BREAKDOWN = 1u, TENSION_LOST = 2u };
    char text[320];
    int issued = 0;
    const int over = fabs(o->E_field) > m->E_breakdown;
    if (over && !(*flags & OVER_BREAKDOWN)) {
        snprintf(text, sizeof text, "t = %.9g s: electric field %.6g V/m exceeds film.E_breakdown = %.6g V/m", t,
                 fabs(o->E_field), m->E_breakdown);
        warn(ctx, text);
        ++issued;
    }
    const int lost = o->F_f <= 0.0;
    if (lost && !(*flags & TENSION_LOST)) {
        snprintf(text, sizeof text,
                 "t = %.9g s: film force F_f = %.6g N <= 0: the membrane has lost tension and would wrinkle; the "
                 "model no longer holds",
                 t, o->F_f);
        warn(ctx, text);
        ++issued;
    }
    *flags = (over ? OVER_BREAKDOWN : 0u) | (lost ? TENSION_LOST : 0u);
    return issued;
}
