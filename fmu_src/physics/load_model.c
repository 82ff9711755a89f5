/* The actuator driving a load (load_model.h): the platform's equation of
 * motion (eq. 30 with the platform free), the built-in load, the end stops
 * and the energy budget, on dea_model.c's film and frame. */
#include "load_model.h"

#include "dea_domain.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Where each state of the film (dea_model.h) sits in the load model's state. */
static const int FROM_FILM[DEA_NSTATES] = {
    [ST_U] = LS_U, [ST_H1] = LS_H1, [ST_H2] = LS_H2, [ST_EB] = LS_EB,
    [ST_ERE] = LS_ERE, [ST_ERL] = LS_ERL, [ST_WEM] = LS_WEM, [ST_H3] = LS_H3, [ST_H4] = LS_H4,
};

void load_solved_states(const LoadModel *m, int *n_solved, int *n_quad)
{
    *n_solved = m->film.all_solved ? LOAD_NSTATES : LOAD_NSOLVED;
    *n_quad = m->film.all_solved ? 0 : LOAD_NQUAD;
}

static void film_view(const double y[LOAD_NSTATES], double yd[DEA_NSTATES])
{
    for (int i = 0; i < DEA_NSTATES; ++i) yd[i] = y[FROM_FILM[i]];
}

int load_model_build(const LoadParams *p, LoadModel *m, char *msg, size_t msg_len)
{
    memset(m, 0, sizeof *m);
    if (dea_model_build(&p->film, &m->film, msg, msg_len) != 0) return -1;
    if (dea_position_check(&m->film, p->stop.x_min, "stop.x_min", msg, msg_len) != 0) return -1;
    if (dea_position_check(&m->film, p->stop.x_max, "stop.x_max", msg, msg_len) != 0) return -1;
    if (!(p->stop.x_min <= p->stop.x_max)) {
        snprintf(msg, msg_len, "stop.x_min = %s m and stop.x_max = %s m: allowed range is stop.x_min <= stop.x_max "
                 "(equal stops clamp the platform)", TXT_NUM(p->stop.x_min), TXT_NUM(p->stop.x_max));
        return -1;
    }
    if (!(p->x_start >= p->stop.x_min && p->x_start <= p->stop.x_max)) {
        snprintf(msg, msg_len, "x_start = %s m is out of range: the platform starts between the stops, allowed "
                 "range is [stop.x_min, stop.x_max] = [%s, %s] m", TXT_NUM(p->x_start), TXT_NUM(p->stop.x_min),
                 TXT_NUM(p->stop.x_max));
        return -1;
    }
    /* the load's forces stay finite over the stroke (DEA_MAGNITUDE_LIMIT) */
    const double reach = fmax(fabs(p->stop.x_max - p->load.x0), fabs(p->stop.x_min - p->load.x0));
    if (!(p->load.k * reach <= DEA_MAGNITUDE_LIMIT)) {
        snprintf(msg, msg_len, "load.k = %s N/m with load.x0 = %s m: the spring force k |x - x0| between the stops "
                 "reaches %g N, allowed range is up to 2^1000 N", TXT_NUM(p->load.k), TXT_NUM(p->load.x0),
                 p->load.k * reach);
        return -1;
    }
    if (!(fabs(p->load.F0) <= DEA_MAGNITUDE_LIMIT)) {
        snprintf(msg, msg_len, "load.F0 = %s N is out of range: allowed range is [-2^1000, 2^1000] N",
                 TXT_NUM(p->load.F0));
        return -1;
    }
    m->x_start = p->x_start;
    m->load_m = p->load.m;
    m->k = p->load.k;
    m->x0 = p->load.x0;
    m->c = p->load.c;
    m->F0 = p->load.F0;
    m->x_min = p->stop.x_min;
    m->x_max = p->stop.x_max;
    m->e = p->stop.e;
    /* eq. (30): the slider (with the frame), the film's equivalent mass and
     * the load move together */
    m->mass = (m->film.frame_enabled ? m->film.moving_mass : p->film.film.m_eq) + p->load.m;
    return 0;
}

/* load_evaluate on the film's states yd (film_view of y). */
static void evaluate_film(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                          const double yd[DEA_NSTATES], LoadEval *e)
{
    const double x = y[LS_X], v = y[LS_V];
    const DeaModel *f = &m->film;
    /* the film and the frame at a = -g: the frame's force is then its
     * springs' alone, F_s,static (the inertia term (a + g) vanishes) */
    e->point = (DeaPoint){x, v, -f->g, in->V_B, ref->V_ref};
    e->sigma_e = dea_elastic_stress(f, x);
    dea_outputs_at_stress(f, &e->point, e->sigma_e, yd, &e->film);
    e->F_static = e->film.F_s;
    e->F_load = m->F0 - m->k * (x - m->x0) - m->c * v;
    e->F_free = in->F_ext + e->F_load - e->film.F_f - e->F_static - m->mass * f->g;
    if (ref->contact == CONTACT_NONE) {
        e->a = e->F_free / m->mass;
        e->F_stop = 0.0;
    } else {
        e->a = 0.0;
        e->F_stop = -e->F_free;
    }
    e->point.a = e->a;
    /* the frame force with its inertia term as the first FMU reports it */
    if (f->frame_enabled) e->film.F_s = e->F_static + f->moving_mass * (e->a + f->g);
    e->film.F_a = e->film.F_f + e->film.F_s;
}

void load_evaluate(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                   LoadEval *e)
{
    double yd[DEA_NSTATES];
    film_view(y, yd);
    evaluate_film(m, in, ref, y, yd, e);
}

void load_rates(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                double ydot[LOAD_NSTATES])
{
    LoadEval e;
    double yd[DEA_NSTATES], rd[DEA_NSTATES];
    film_view(y, yd);
    evaluate_film(m, in, ref, y, yd, &e);
    /* the film's rates at the same point, its elastic stress computed once */
    dea_rates_at_stress(&m->film, &e.point, e.sigma_e, yd, rd);
    for (int i = 0; i < DEA_NSTATES; ++i) ydot[FROM_FILM[i]] = rd[i];
    const double v = y[LS_V];
    const int free = ref->contact == CONTACT_NONE;
    ydot[LS_X] = free ? v : 0.0;
    ydot[LS_V] = e.a;
    ydot[LS_WEXT] = in->F_ext * v;
    ydot[LS_EDAMP] = m->c * v * v;
    ydot[LS_WVE] = e.film.F_ve * v;
    ydot[LS_EIMP] = 0.0;
}

/* The partials of the acceleration (free) or of the stop's force (in
 * contact) by every state and input: d F_free / d(.) first. */
typedef struct {
    double by_state[LOAD_NSTATES];
    double by_input[LOAD_NINPUTS];
} ForcePartials;

static void free_force_partials(const LoadModel *m, const DeaOutputPartials *dd, ForcePartials *F)
{
    memset(F, 0, sizeof *F);
    /* F_free = F_ext + F0 - k (x - x0) - c v - F_f(u, h, x) - F_static(x) - M g */
    for (int j = 0; j < DEA_NSTATES; ++j) F->by_state[FROM_FILM[j]] = -dd->by_state[j].F_f;
    F->by_state[LS_X] = -m->k - dd->by_input[IN_X].F_f - (m->film.frame_enabled ? dd->by_input[IN_X].F_s : 0.0);
    F->by_state[LS_V] = -m->c - dd->by_input[IN_V].F_f;
    F->by_input[LIN_V_B] = -dd->by_input[IN_V_B].F_f;
    F->by_input[LIN_F_EXT] = 1.0;
}

/* d a / d(.) (free) and d F_stop / d(.) (contact) from d F_free / d(.). */
static void motion_partials(const LoadModel *m, const LoadRef *ref, const ForcePartials *F, ForcePartials *da,
                            ForcePartials *dstop)
{
    const int free = ref->contact == CONTACT_NONE;
    for (int j = 0; j < LOAD_NSTATES; ++j) {
        da->by_state[j] = free ? F->by_state[j] / m->mass : 0.0;
        dstop->by_state[j] = free ? 0.0 : -F->by_state[j];
    }
    for (int k = 0; k < LOAD_NINPUTS; ++k) {
        da->by_input[k] = free ? F->by_input[k] / m->mass : 0.0;
        dstop->by_input[k] = free ? 0.0 : -F->by_input[k];
    }
}

void load_rates_partials(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                         double J[LOAD_NSTATES][LOAD_NSTATES], double Jin[LOAD_NSTATES][LOAD_NINPUTS])
{
    memset(J, 0, sizeof(double) * LOAD_NSTATES * LOAD_NSTATES);
    memset(Jin, 0, sizeof(double) * LOAD_NSTATES * LOAD_NINPUTS);
    LoadEval e;
    double yd[DEA_NSTATES];
    film_view(y, yd);
    evaluate_film(m, in, ref, y, yd, &e);
    double Jd[DEA_NSTATES][DEA_NSTATES], Jind[DEA_NSTATES][DEA_NINPUTS];
    dea_rates_partials(&m->film, &e.point, yd, Jd, Jind);
    DeaOutputPartials dd;
    dea_outputs_partials(&m->film, &e.point, yd, &dd);
    ForcePartials F, da, dstop;
    free_force_partials(m, &dd, &F);
    motion_partials(m, ref, &F, &da, &dstop);
    /* the film's states: their rates at the point (x, v) of the platform */
    for (int i = 0; i < DEA_NSTATES; ++i) {
        const int r = FROM_FILM[i];
        for (int j = 0; j < DEA_NSTATES; ++j) J[r][FROM_FILM[j]] = Jd[i][j];
        J[r][LS_X] += Jind[i][IN_X];
        J[r][LS_V] += Jind[i][IN_V];
        Jin[r][LIN_V_B] = Jind[i][IN_V_B];
        /* (the film's rates do not depend on a: Jind[i][IN_A] = 0) */
    }
    const int free = ref->contact == CONTACT_NONE;
    const double v = y[LS_V];
    if (free) J[LS_X][LS_V] = 1.0;
    for (int j = 0; j < LOAD_NSTATES; ++j) J[LS_V][j] = da.by_state[j];
    for (int k = 0; k < LOAD_NINPUTS; ++k) Jin[LS_V][k] = da.by_input[k];
    J[LS_WEXT][LS_V] = in->F_ext;
    Jin[LS_WEXT][LIN_F_EXT] = v;
    J[LS_EDAMP][LS_V] = 2.0 * m->c * v;
    J[LS_WVE][LS_V] = e.film.F_ve;
    J[LS_WVE][LS_X] = dd.by_input[IN_X].F_ve * v;
    for (int b = 0; b < DEA_PRONY_TERMS; ++b)
        J[LS_WVE][FROM_FILM[DEA_HISTORY_STATE[b]]] = dd.by_state[DEA_HISTORY_STATE[b]].F_ve * v;
}

static double load_potential(const LoadModel *m, double x)
{
    /* the spring, the constant force and gravity on the moving mass,
     * relative to x_start for the last two */
    const double s = x - m->x0;
    return 0.5 * m->k * s * s - m->F0 * (x - m->x_start) + m->mass * m->film.g * (x - m->x_start);
}

void load_outputs(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                  LoadOutputs *out)
{
    LoadEval e;
    load_evaluate(m, in, ref, y, &e);
    out->film = e.film;
    out->x = y[LS_X];
    out->v = y[LS_V];
    out->a = e.a;
    out->F_stop = e.F_stop;
    out->F_load = e.F_load;
    out->E_kin = 0.5 * m->mass * y[LS_V] * y[LS_V];
    out->U_load = load_potential(m, y[LS_X]);
    out->W_ext = y[LS_WEXT];
    out->E_damp = y[LS_EDAMP];
    out->W_ve = y[LS_WVE];
    out->E_impact = y[LS_EIMP];
}

#define NFILM (sizeof(DeaOutputs) / sizeof(double))

void load_outputs_partials(const LoadModel *m, const LoadInputs *in, const LoadRef *ref,
                           const double y[LOAD_NSTATES], LoadOutputPartials *d)
{
    memset(d, 0, sizeof *d);
    LoadEval e;
    double yd[DEA_NSTATES];
    film_view(y, yd);
    evaluate_film(m, in, ref, y, yd, &e);
    DeaOutputPartials dd;
    dea_outputs_partials(&m->film, &e.point, yd, &dd);
    ForcePartials F, da, dstop;
    free_force_partials(m, &dd, &F);
    motion_partials(m, ref, &F, &da, &dstop);
    /* the film's outputs: through the film's states, x, v, V_B directly,
     * and through a (the frame's inertia term) */
    const double *by_a = (const double *)&dd.by_input[IN_A];
    for (size_t f = 0; f < NFILM; ++f) {
        for (int j = 0; j < DEA_NSTATES; ++j)
            ((double *)&d->by_state[FROM_FILM[j]].film)[f] = ((const double *)&dd.by_state[j])[f];
        ((double *)&d->by_state[LS_X].film)[f] += ((const double *)&dd.by_input[IN_X])[f];
        ((double *)&d->by_state[LS_V].film)[f] += ((const double *)&dd.by_input[IN_V])[f];
        ((double *)&d->by_input[LIN_V_B].film)[f] = ((const double *)&dd.by_input[IN_V_B])[f];
        for (int j = 0; j < LOAD_NSTATES; ++j) ((double *)&d->by_state[j].film)[f] += by_a[f] * da.by_state[j];
        for (int k = 0; k < LOAD_NINPUTS; ++k) ((double *)&d->by_input[k].film)[f] += by_a[f] * da.by_input[k];
    }
    for (int j = 0; j < LOAD_NSTATES; ++j) {
        d->by_state[j].a = da.by_state[j];
        d->by_state[j].F_stop = dstop.by_state[j];
    }
    for (int k = 0; k < LOAD_NINPUTS; ++k) {
        d->by_input[k].a = da.by_input[k];
        d->by_input[k].F_stop = dstop.by_input[k];
    }
    d->by_state[LS_X].x = 1.0;
    d->by_state[LS_V].v = 1.0;
    d->by_state[LS_X].F_load = -m->k;
    d->by_state[LS_V].F_load = -m->c;
    d->by_state[LS_V].E_kin = m->mass * y[LS_V];
    d->by_state[LS_X].U_load = m->k * (y[LS_X] - m->x0) - m->F0 + m->mass * m->film.g;
    d->by_state[LS_WEXT].W_ext = 1.0;
    d->by_state[LS_EDAMP].E_damp = 1.0;
    d->by_state[LS_WVE].W_ve = 1.0;
    d->by_state[LS_EIMP].E_impact = 1.0;
}

void load_roots(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                double g[LOAD_NROOTS])
{
    LoadEval e;
    load_evaluate(m, in, ref, y, &e);
    /* the stops' roots, dimensionless (only their sign matters): the
     * distance to a stop as a fraction of the stroke while free, the stop's
     * force in newtons in contact */
    const double stroke = m->x_max - m->x_min;
    const double to_min = stroke > 0.0 ? (y[LS_X] - m->x_min) / stroke : 1.0;
    const double to_max = stroke > 0.0 ? (m->x_max - y[LS_X]) / stroke : 1.0;
    switch (ref->contact) {
    case CONTACT_MIN: g[0] = e.F_stop / 1.0, g[1] = to_max; break;
    case CONTACT_MAX: g[0] = to_min, g[1] = -e.F_stop / 1.0; break;
    case CONTACT_CLAMPED: g[0] = g[1] = 1.0; break;
    default: g[0] = to_min, g[1] = to_max; break;
    }
    g[2] = e.film.F_f;
    g[3] = fabs(e.film.E_field) - m->film.E_breakdown;
}

/* The force the stop on `side` must give to hold the platform at rest
 * against it (>= 0 at x_min, <= 0 at x_max when it presses on it). */
static double holding_force(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                            int side)
{
    double at_rest[LOAD_NSTATES];
    memcpy(at_rest, y, sizeof at_rest);
    at_rest[LS_X] = side == CONTACT_MIN ? m->x_min : m->x_max;
    at_rest[LS_V] = 0.0;
    const LoadRef touching = {ref->V_ref, side};
    LoadEval e;
    load_evaluate(m, in, &touching, at_rest, &e);
    return e.F_stop;
}

static int presses(int side, double F_stop) { return side == CONTACT_MIN ? F_stop > 0.0 : F_stop < 0.0; }

int load_event(const LoadModel *m, const LoadInputs *in, double x_tol, double y[LOAD_NSTATES], LoadRef *ref)
{
    const double x = y[LS_X], v = y[LS_V];
    if (ref->contact == CONTACT_CLAMPED) return 0;
    if (ref->contact == CONTACT_MIN || ref->contact == CONTACT_MAX) {
        /* release when the stop would have to pull */
        const double F_hold = holding_force(m, in, ref, y, ref->contact);
        if (presses(ref->contact, F_hold) || F_hold == 0.0) return 0;
        ref->contact = CONTACT_NONE;
        y[LS_V] = 0.0;
        return 1;
    }
    int side = CONTACT_NONE;
    if (x <= m->x_min + x_tol && v <= 0.0) side = CONTACT_MIN;
    else if (x >= m->x_max - x_tol && v >= 0.0) side = CONTACT_MAX;
    if (side == CONTACT_NONE) return 0;
    /* the force that would hold it at rest on that stop (it depends on
     * neither the velocity nor the impact's loss) */
    const double F_hold = holding_force(m, in, ref, y, side);
    /* at rest on the stop and pulled away from it: nothing happens */
    if (v == 0.0 && !presses(side, F_hold)) return 0;
    /* the impact: v+ = -e v-, the kinetic energy lost kept in E_impact */
    const double v_out = -m->e * v;
    y[LS_EIMP] += 0.5 * m->mass * (v * v - v_out * v_out);
    y[LS_X] = side == CONTACT_MIN ? m->x_min : m->x_max;
    y[LS_V] = v_out;
    if (presses(side, F_hold)) {
        /* the bounce rises v+^2 / (2 a) against the deceleration a that
         * presses it back: lower than the tolerance, it comes to rest */
        const double rise = v_out * v_out * m->mass / (2.0 * fabs(F_hold));
        if (rise <= x_tol) {
            y[LS_EIMP] += 0.5 * m->mass * v_out * v_out;
            y[LS_V] = 0.0;
            ref->contact = side;
        }
    }
    return 1;
}

void load_initial_state(const LoadModel *m, const LoadInputs *in, double y[LOAD_NSTATES], LoadRef *ref)
{
    memset(y, 0, sizeof(double) * LOAD_NSTATES);
    double yd[DEA_NSTATES];
    const DeaInputs at = {in->V_B, m->x_start, 0.0, 0.0};
    dea_initial_state(&m->film, &at, yd);
    for (int i = 0; i < DEA_NSTATES; ++i) y[FROM_FILM[i]] = yd[i];
    y[LS_X] = m->x_start;
    *ref = (LoadRef){in->V_B, CONTACT_NONE};
    if (m->x_min == m->x_max) {
        ref->contact = CONTACT_CLAMPED;
        return;
    }
    /* at rest on a stop that the net force presses it against: in contact */
    const int side = m->x_start == m->x_min ? CONTACT_MIN : m->x_start == m->x_max ? CONTACT_MAX : CONTACT_NONE;
    if (side != CONTACT_NONE && (presses(side, holding_force(m, in, ref, y, side)))) ref->contact = side;
}

void load_state_nominals(const LoadModel *m, double nominal[LOAD_NSTATES])
{
    double film[DEA_NSTATES];
    dea_state_nominals(&m->film, film);
    for (int i = 0; i < DEA_NSTATES; ++i) nominal[FROM_FILM[i]] = film[i];
    const double x_scale = fmax(fabs(m->x_min), fabs(m->x_max));
    nominal[LS_X] = x_scale > 0.0 && isfinite(x_scale) ? x_scale : 1.0;
    nominal[LS_V] = nominal[LS_X] / 1.0;
    for (int i = LS_WEXT; i <= LS_EIMP; ++i) nominal[i] = film[ST_EB];
}

void load_state_offsets(const LoadModel *m, const double y[LOAD_NSTATES], double offset[LOAD_NSTATES],
                        double limit[LOAD_NSTATES])
{
    double yd[DEA_NSTATES], od[DEA_NSTATES], ld[DEA_NSTATES];
    film_view(y, yd);
    dea_state_offsets(&m->film, yd, od, ld);
    for (int i = 0; i < LOAD_NSTATES; ++i) offset[i] = 0.0, limit[i] = INFINITY;
    for (int i = 0; i < DEA_NSTATES; ++i) offset[FROM_FILM[i]] = od[i], limit[FROM_FILM[i]] = ld[i];
}

void load_state_scales(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                       double scale[LOAD_NSTATES])
{
    double yd[DEA_NSTATES], sd[DEA_NSTATES];
    film_view(y, yd);
    const DeaInputs at = {in->V_B, y[LS_X], y[LS_V], 0.0};
    dea_state_scales(&m->film, &at, yd, sd);
    for (int i = 0; i < DEA_NSTATES; ++i) scale[FROM_FILM[i]] = sd[i];
    /* position: the stops' magnitude; velocity: that length per second */
    const double x_scale = fmax(fmax(fabs(m->x_min), fabs(m->x_max)), fabs(y[LS_X]));
    scale[LS_X] = x_scale;
    scale[LS_V] = fmax(x_scale / 1.0, fabs(y[LS_V]));
    /* mechanical energies: the forces acting times the position's scale */
    LoadEval e;
    load_evaluate(m, in, ref, y, &e);
    const double F = fmax(fmax(fabs(e.film.F_ve), fabs(in->F_ext)), fmax(fabs(e.F_load), 1e-3));
    for (int i = LS_EB; i <= LS_WEM; ++i) scale[i] = fmax(scale[i], fmax(F * x_scale, fabs(y[i])));
    for (int i = LS_WEXT; i <= LS_EIMP; ++i) scale[i] = fmax(F * x_scale, fabs(y[i]));
}
