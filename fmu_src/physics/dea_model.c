#include "dea_model.h"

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

static void voltage_limit_prepare(DeaModel *m);

void dea_solved_states(const DeaModel *m, int *n_solved, int *n_quad)
{
    *n_solved = m->all_solved ? DEA_NSTATES : DEA_NODE;
    *n_quad = m->all_solved ? 0 : DEA_NQUAD;
}

/* The film's law and deformation hold together: sum c_i <= 1 (eq. 14), a
 * stable elastic response (eq. 13), a prestretch and a frame only for the
 * seed's pure shear.  0, or -1 with the message. */
static int check_film_law(const DeaParams *p, char *msg, size_t msg_len)
{
    const int extra_terms = p->prony.c3 != 0.0 || p->prony.c4 != 0.0;
    const double c_sum = p->prony.c1 + p->prony.c2 + p->prony.c3 + p->prony.c4;
    if (extra_terms && c_sum > 1.0) {
        snprintf(msg, msg_len,
                 "prony.c1 + prony.c2 + prony.c3 + prony.c4 = %s (c1 = %s, c2 = %s, c3 = %s, c4 = %s) is out of "
                 "range: allowed range is [0, 1], so that c0 = 1 - sum c_i >= 0 (eq. 14)",
                 TXT_NUM(c_sum), TXT_NUM(p->prony.c1), TXT_NUM(p->prony.c2), TXT_NUM(p->prony.c3),
                 TXT_NUM(p->prony.c4));
        return -1;
    }
    if (c_sum > 1.0) {
        snprintf(msg, msg_len,
                 "prony.c1 + prony.c2 = %s (c1 = %s, c2 = %s) is out of range: allowed range "
                 "is [0, 1], so that c0 = 1 - c1 - c2 >= 0 (eq. 14)",
                 TXT_NUM(c_sum), TXT_NUM(p->prony.c1), TXT_NUM(p->prony.c2));
        return -1;
    }
    /* eq. (13) is a stable (increasing) elastic response when every term is */
    const double ma1 = p->ogden.mu1 * p->ogden.alpha1, ma2 = p->ogden.mu2 * p->ogden.alpha2,
                 ma3 = p->ogden.mu3 * p->ogden.alpha3;
    if (ma1 < 0.0 || ma2 < 0.0 || ma3 < 0.0 || !(ma1 + ma2 + ma3 > 0.0)) {
        snprintf(msg, msg_len,
                 "ogden.mu1 * ogden.alpha1 = %s, ogden.mu2 * ogden.alpha2 = %s and ogden.mu3 * ogden.alpha3 = %s "
                 "are out of range: each must be >= 0 and their sum > 0 for a stable elastic response (eq. 13)",
                 TXT_NUM(ma1), TXT_NUM(ma2), TXT_NUM(ma3));
        return -1;
    }

    const Deformation mode = (Deformation)p->film.deformation;
    if (mode != DEFORMATION_PURE_SHEAR && p->film.lambda_p != 1.0) {
        snprintf(msg, msg_len, "film.lambda_p = %s is out of range with film.deformation = %d (%s): a width "
                 "prestretch belongs to pure shear; allowed value is 1", TXT_NUM(p->film.lambda_p), p->film.deformation,
                 mode == DEFORMATION_UNIAXIAL ? "uniaxial" : "equibiaxial");
        return -1;
    }
    if (mode != DEFORMATION_PURE_SHEAR && p->frame.enabled) {
        snprintf(msg, msg_len, "frame.enabled = true is out of range with film.deformation = %d: a uniaxial or "
                 "equibiaxial film is a test specimen, without the actuator's frame; allowed value is false",
                 p->film.deformation);
        return -1;
    }
    return 0;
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
    /* the third Ogden term costs nothing unless it is given (mu3 != 0) */
    m->ogden = (OgdenParams){p->ogden.mu3 != 0.0 ? 3 : 2, {p->ogden.mu1, p->ogden.mu2, p->ogden.mu3},
                             {p->ogden.alpha1, p->ogden.alpha2, p->ogden.alpha3}};
    m->ogden_film = ogden_in(&m->ogden, mode, p->film.lambda_p);
    /* branches 3 and 4 cost nothing unless given (c3, c4 != 0); then CVODE
     * solves every state, since their histories follow the energies in the
     * state vector */
    const int n_prony = p->prony.c4 != 0.0 ? 4 : p->prony.c3 != 0.0 ? 3 : 2;
    m->prony = (PronyParams){n_prony, {p->prony.c1, p->prony.c2, p->prony.c3, p->prony.c4},
                             {p->prony.nu1, p->prony.nu2, p->prony.nu3, p->prony.nu4}};
    m->all_solved = n_prony > 2;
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
    if (check_film_law(p, msg, msg_len) != 0) return -1;
    assemble(p, m);
    /* eq. (6): the Maxwell stress eps E^2 must stay representable up to the
     * breakdown field, the largest field the film is meant to carry */
    const double ln_limit = log(DEA_MAGNITUDE_LIMIT);
    if (log(VACUUM_PERMITTIVITY * p->film.eps_r) + 2.0 * log(p->film.E_breakdown) > ln_limit) {
        snprintf(msg, msg_len,
                 "film.eps_r = %s and film.E_breakdown = %s V/m are out of range: the Maxwell stress "
                 "at the breakdown field, eps0 eps_r E_breakdown^2 (eq. 6), would exceed 2^1000 Pa; "
                 "allowed range of film.eps_r is [1, %s] at this E_breakdown",
                 TXT_NUM(p->film.eps_r), TXT_NUM(p->film.E_breakdown),
                 TXT_BOUND(DEA_MAGNITUDE_LIMIT / (VACUUM_PERMITTIVITY * p->film.E_breakdown * p->film.E_breakdown)));
        return -1;
    }

    voltage_limit_prepare(m);
    dea_film_range(m, &m->film_x_min, &m->film_x_max);
    m->x_min = m->film_x_min;
    m->x_max = m->film_x_max;
    if (m->frame_enabled) {
        double lo, hi;
        frame_usable_reach(&m->frame, &lo, &hi);
        if (!frame_reaches(&m->frame, p->frame.r_s0)) {
            double glo, ghi;
            frame_reach(&m->frame, &glo, &ghi);
            snprintf(msg, msg_len,
                     "frame.r_s0 = %s m is out of range: links frame.r_c = %s m and frame.r_r = %s m "
                     "reach (%s, %s) m, and the model holds %g (r_c + r_r) inside those ends: allowed "
                     "range is [%.9g, %.9g] m",
                     TXT_NUM(p->frame.r_s0), TXT_NUM(p->frame.r_c), TXT_NUM(p->frame.r_r), TXT_BOUND(glo),
                     TXT_BOUND(ghi), FRAME_REACH_MARGIN, lo, hi);
            return -1;
        }
        /* the film must stay finite wherever the frame can take it */
        if (dea_film_range_check(m, lo, hi, "that the frame reaches", msg, msg_len) != 0) return -1;
        m->x_min = fmax(m->x_min, lo);
        m->x_max = fmin(m->x_max, hi);
    }
    m->volt.everywhere = m->x_max > 0.0 ? dea_voltage_limit(m, m->x_max) : 0.0;
    /* eq. (4): the resistances enter the rates and their partials as R, 1/R
     * and 1/(R C): each within 2^1000 wherever the film can be, so that the
     * circuit's rate (-1/(R_E C) - 1/(R_L C)) and the losses R_E i^2 stay
     * finite with their derivatives */
    const double C_min = film_capacitance(&m->geom, m->x_min);
    const double R_min = 1.0 / (DEA_MAGNITUDE_LIMIT * C_min);
    const char *const R_NAME[2] = {"elec.R_E", "elec.R_L"};
    const double R[2] = {p->elec.R_E, p->elec.R_L};
    for (int k = 0; k < 2; ++k)
        if (!(R[k] >= R_min && R[k] <= DEA_MAGNITUDE_LIMIT)) {
            snprintf(msg, msg_len,
                     "%s = %s Ohm is out of range: allowed range is [%s, 2^1000 = %s] Ohm (the circuit's rate "
                     "1/(R C_DE) of eq. 4 stays within 2^1000 1/s down to the smallest capacitance, %s F at x = %s m)",
                     R_NAME[k], TXT_NUM(R[k]), TXT_BOUND(R_min), TXT_BOUND(DEA_MAGNITUDE_LIMIT), TXT_NUM(C_min),
                     TXT_NUM(m->x_min));
            return -1;
        }
    return 0;
}

/* What bounds the film's finite range at one end. */
enum { BY_STRETCH, BY_OGDEN_POWER, BY_OGDEN_COMPRESSION = BY_OGDEN_POWER + OGDEN_MAX_TERMS,
       BY_THICKNESS = BY_OGDEN_COMPRESSION + OGDEN_MAX_TERMS, BY_CAPACITANCE, BY_NOTHING };

static const char *film_bound_name(int by, char *buf, size_t n)
{
    if (by >= BY_OGDEN_POWER && by < BY_OGDEN_POWER + OGDEN_MAX_TERMS)
        snprintf(buf, n, "ogden.mu%d lambda^ogden.alpha%d of eq. 13", by - BY_OGDEN_POWER + 1, by - BY_OGDEN_POWER + 1);
    else if (by >= BY_OGDEN_COMPRESSION && by < BY_OGDEN_COMPRESSION + OGDEN_MAX_TERMS)
        snprintf(buf, n, "ogden.mu%d (lambda lambda_p)^-ogden.alpha%d of eq. 13", by - BY_OGDEN_COMPRESSION + 1,
                 by - BY_OGDEN_COMPRESSION + 1);
    else if (by == BY_THICKNESS) snprintf(buf, n, "the thickness z of eq. 1");
    else if (by == BY_CAPACITANCE) snprintf(buf, n, "the capacitance C_DE of eq. 2");
    else snprintf(buf, n, "the stretch lambda");
    return buf;
}

/* lo = max(lo, v), remembering what set it; the same for hi = min(hi, v). */
static void raise_to(double *lo, int *lo_by, double v, int by)
{
    if (v > *lo) *lo = v, *lo_by = by;
}
static void lower_to(double *hi, int *hi_by, double v, int by)
{
    if (v < *hi) *hi = v, *hi_by = by;
}

static void film_range_by(const DeaModel *m, double *x_min, double *x_max, int *min_by, int *max_by)
{
    const double ln_limit = log(DEA_MAGNITUDE_LIMIT);
    const double ln_lp = log(m->geom.lambda_p), b = m->thinning; /* lambda_3 = lambda^-b / lambda_p */
    double lo = -ln_limit, hi = ln_limit; /* ln lambda: the stretch itself */
    *min_by = *max_by = BY_STRETCH;
    for (int k = 0; k < m->ogden.n; ++k) {
        const double mu = m->ogden.mu[k], a = m->ogden.alpha[k];
        if (mu == 0.0 || a == 0.0) continue;
        /* |mu| lambda^|a| <= limit for the growing power of eq. (13) */
        const double room = ln_limit - log(fabs(mu));
        const double w = room > 0.0 ? room / fabs(a) : -INFINITY;
        if (a > 0.0) { /* lambda^a grows with lambda, lambda_3^a as it shrinks */
            lower_to(&hi, max_by, w, BY_OGDEN_POWER + k);
            raise_to(&lo, min_by, (-w - ln_lp) / b, BY_OGDEN_COMPRESSION + k);
        } else {
            raise_to(&lo, min_by, -w, BY_OGDEN_POWER + k);
            lower_to(&hi, max_by, (w - ln_lp) / b, BY_OGDEN_COMPRESSION + k);
        }
    }
    /* thickness z = z' lambda^-b / lambda_p, eq. (1), within [1/limit, limit] */
    const double ln_z = log(m->geom.z_ref);
    lower_to(&hi, max_by, (ln_z - ln_lp + ln_limit) / b, BY_THICKNESS);
    raise_to(&lo, min_by, (ln_z - ln_lp - ln_limit) / b, BY_THICKNESS);
    /* capacitance C = c x^k, eq. (2), within [1/limit, limit] */
    const double ln_x_ref = log(m->geom.x_ref), k_c = m->cap_k;
    const double ln_c = log(m->geom.eps) + log(m->geom.y_ref) + 2.0 * ln_lp - ln_z + (1.0 - k_c) * ln_x_ref;
    lower_to(&hi, max_by, (ln_limit - ln_c) / k_c - ln_x_ref, BY_CAPACITANCE);
    raise_to(&lo, min_by, (-ln_limit - ln_c) / k_c - ln_x_ref, BY_CAPACITANCE);
    if (!(lo < hi)) { /* empty */
        *x_min = INFINITY, *x_max = -INFINITY;
        return;
    }
    *x_min = m->geom.x_ref * exp(lo);
    *x_max = m->geom.x_ref * exp(hi);
}

void dea_film_range(const DeaModel *m, double *x_min, double *x_max)
{
    int min_by, max_by;
    film_range_by(m, x_min, x_max, &min_by, &max_by);
}

int dea_film_range_check(const DeaModel *m, double x_lo, double x_hi, const char *what, char *msg,
                         size_t msg_len)
{
    const double ln_limit = log(DEA_MAGNITUDE_LIMIT);
    const double ln_lp = log(m->geom.lambda_p), b = m->thinning;
    const double la = log(x_lo / m->geom.x_ref), lb = log(x_hi / m->geom.x_ref);
    static const char *const MU[OGDEN_MAX_TERMS] = {"ogden.mu1", "ogden.mu2", "ogden.mu3"};
    static const char *const ALPHA[OGDEN_MAX_TERMS] = {"ogden.alpha1", "ogden.alpha2", "ogden.alpha3"};
    for (int k = 0; k < m->ogden.n; ++k) {
        const double mu = m->ogden.mu[k], a = m->ogden.alpha[k];
        if (mu == 0.0 || a == 0.0) continue;
        const double room = ln_limit - log(fabs(mu));
        if (!(room > 0.0)) {
            snprintf(msg, msg_len, "%s = %s Pa is out of range: allowed range is [-%s, %s] (2^1000)", MU[k],
                     TXT_NUM(mu), TXT_BOUND(DEA_MAGNITUDE_LIMIT), TXT_BOUND(DEA_MAGNITUDE_LIMIT));
            return -1;
        }
        /* the largest |ln| of the growing power over the stretch range */
        const double span = a > 0.0 ? fmax(lb, -(b * la + ln_lp)) : fmax(-la, b * lb + ln_lp);
        if (span <= 0.0) continue; /* both powers stay below 1 */
        const double a_max = room / span;
        if (fabs(a) > a_max) {
            snprintf(msg, msg_len,
                     "%s = %s is out of range: allowed range is %s%s%s over the stretch lambda = %s to %s %s "
                     "(beyond it %s lambda^%s of eq. 13 exceeds 2^1000 Pa)",
                     ALPHA[k], TXT_NUM(a), a > 0.0 ? "[0, " : "[-", TXT_BOUND(a_max), a > 0.0 ? "]" : ", 0]",
                     TXT_BOUND(x_lo / m->geom.x_ref), TXT_BOUND(x_hi / m->geom.x_ref), what, MU[k], ALPHA[k]);
            return -1;
        }
    }
    if (!(x_lo >= m->film_x_min && x_hi <= m->film_x_max)) {
        snprintf(msg, msg_len,
                 "x = %s to %s m %s is out of range: the film's thickness (eq. 1), capacitance (eq. 2) "
                 "and elastic stress (eq. 13) stay within 2^-1000 to 2^1000 for x in [%s, %s] m only",
                 TXT_NUM(x_lo), TXT_NUM(x_hi), what, TXT_BOUND(m->film_x_min), TXT_BOUND(m->film_x_max));
        return -1;
    }
    return 0;
}

int dea_position_check(const DeaModel *m, double x, const char *what, char *msg, size_t msg_len)
{
    /* [x_min, x_max] is the frame's usable reach within the film's range,
     * inside (0, inf): one comparison each way for a position that holds */
    if (x >= m->x_min && x <= m->x_max && x > 0.0) return 0;
    if (!(isfinite(x) && x > 0.0)) {
        snprintf(msg, msg_len, "%s = %s m is out of range: allowed range is (0, inf)", what, TXT_NUM(x));
        return -1;
    }
    if (m->frame_enabled && !frame_reaches(&m->frame, x)) {
        double lo, hi, glo, ghi;
        frame_usable_reach(&m->frame, &lo, &hi);
        frame_reach(&m->frame, &glo, &ghi);
        snprintf(msg, msg_len,
                 "%s = %s m is out of range: the frame (r_c = %s m, r_r = %s m) reaches (%s, %s) m, and "
                 "the model holds %g (r_c + r_r) inside those ends (eqs. 26-29): allowed range is [%.9g, %.9g] m",
                 what, TXT_NUM(x), TXT_NUM(m->frame.r_c), TXT_NUM(m->frame.r_r), TXT_BOUND(glo), TXT_BOUND(ghi),
                 FRAME_REACH_MARGIN, lo, hi);
        return -1;
    }
    if (!(x >= m->film_x_min && x <= m->film_x_max)) {
        double lo, hi;
        int min_by, max_by;
        film_range_by(m, &lo, &hi, &min_by, &max_by);
        char cause[96];
        if (!(lo <= hi)) {
            snprintf(msg, msg_len, "%s = %s m is out of range: the film model holds nowhere with these parameters "
                     "(%s and %s cannot both stay within 2^1000)", what, TXT_NUM(x),
                     film_bound_name(min_by, (char[96]){0}, 96), film_bound_name(max_by, cause, sizeof cause));
            return -1;
        }
        snprintf(msg, msg_len,
                 "%s = %s m is out of range: allowed range is [%.9g, %.9g] m, where %s stays within "
                 "[2^-1000, 2^1000]",
                 what, TXT_NUM(x), lo, hi, film_bound_name(x < lo ? min_by : max_by, cause, sizeof cause));
        return -1;
    }
    return 0;
}

/* The voltage limit's coefficients (dea_voltage_limit), once per model:
 * each of the three quantities grows as V_B^2 times a coefficient, the
 * Maxwell stress's as x and the stored energy's as x^2, the power's not at
 * all; their logarithms at x = 1 m, so that no product of parameters can
 * overflow, and the limit's closed form A / sqrt(x), B, C / x when its
 * factors are representable. */
static void voltage_limit_prepare(DeaModel *m)
{
    VoltageLimit *v = &m->volt;
    const double ln_limit = log(DEA_MAGNITUDE_LIMIT);
    /* eps y_p / z = eps y_p lambda_p x / (z' x'), eq. (1); C / 2 of eq. (2) */
    const double ln_shape = log(m->geom.eps) + log(m->geom.lambda_p * m->geom.y_ref) + log(m->geom.lambda_p) -
                            log(m->geom.z_ref) - log(m->geom.x_ref);
    v->ln_maxwell = ln_shape;
    v->ln_power = -log(fmin(m->circ.R_E, m->circ.R_L)); /* V^2/R_E from the source, V^2/R_L leaking */
    v->ln_energy = ln_shape - log(2.0);
    if (m->geom.mode != DEFORMATION_PURE_SHEAR) {
        /* C = c x^k with c = eps y' x'^(1-k) / z': the Maxwell force (k/2) c x^(k-1) V^2,
         * the energy c x^k V^2 / 2; the logarithms only */
        const double k = m->cap_k;
        const double ln_c = log(m->geom.eps) + log(m->geom.y_ref) - log(m->geom.z_ref) + (1.0 - k) * log(m->geom.x_ref);
        v->ln_maxwell = log(0.5 * k) + ln_c;
        v->ln_energy = ln_c - log(2.0);
        v->closed_form = 0;
        return;
    }
    v->A = exp(0.5 * (ln_limit - v->ln_maxwell));
    v->B = exp(0.5 * (ln_limit - v->ln_power));
    v->C = exp(0.5 * (ln_limit - v->ln_energy));
    v->closed_form = isfinite(v->A) && isfinite(v->B) && isfinite(v->C) && v->A > DBL_MIN && v->B > DBL_MIN &&
                     v->C > DBL_MIN;
}

double dea_voltage_limit(const DeaModel *m, double x_max)
{
    const VoltageLimit *v = &m->volt;
    /* V_B^2 coef(x) <= 2^1000 for each coefficient: the closed form where
     * its factors are representable and x is within 2^+-500 (1/sqrt(x) and
     * 1/x then are too), logarithms otherwise */
    if (v->closed_form && x_max >= 0x1p-500 && x_max <= 0x1p500)
        return fmin(fmin(v->A / sqrt(x_max), v->B), v->C / x_max);
    const double ln_x = log(x_max), k = m->cap_k;
    const double ln_coef = fmax(v->ln_maxwell + (k - 1.0) * ln_x, fmax(v->ln_power, v->ln_energy + k * ln_x));
    return exp(0.5 * (log(DEA_MAGNITUDE_LIMIT) - ln_coef));
}

int dea_voltage_check(const DeaModel *m, double V_B, double x_max, const char *where, char *msg, size_t msg_len)
{
    /* the common case in one comparison: x_max is inside the model's range */
    if (fabs(V_B) <= m->volt.everywhere && x_max <= m->x_max) return 0;
    const double limit = dea_voltage_limit(m, x_max);
    if (fabs(V_B) <= limit) return 0;
    snprintf(msg, msg_len,
             "input V_B = %s V is out of range: allowed range is [-%s, %s] V %s %s m (beyond it the Maxwell force of "
             "eq. 7, the power V_B^2 / R_E or V_B^2 / R_L or the stored energy C V_B^2 / 2 exceeds 2^1000)",
             TXT_NUM(V_B), TXT_BOUND(limit), TXT_BOUND(limit), where, TXT_NUM(x_max));
    return -1;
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

/* Electrical quantities on the trajectory at one instant. */
typedef struct {
    double x, v, C, q, V_DE, i_B;
} Electrical;

static Electrical electrical_at(const DeaModel *m, const DeaTrajectory *tr, double t, double u)
{
    Electrical e;
    e.x = dea_trajectory_position(tr, t);
    e.v = dea_trajectory_velocity(tr, t);
    e.C = film_capacitance(&m->geom, e.x);
    e.q = film_charge_from_deficit(&m->circ, u, e.C, tr->V_B);
    e.V_DE = e.q / e.C;
    e.i_B = film_deficit_current(&m->circ, e.C, tr->V_B, u, e.C, tr->V_B);
    return e;
}

/* du/dt on the trajectory (eq. 4, deficit form). */
static double deficit_rate(const DeaModel *m, const DeaTrajectory *tr, double t, double x, double u)
{
    const double C = film_capacitance(&m->geom, x);
    const double dC_dt = film_capacitance_dx(&m->geom, x) * dea_trajectory_velocity(tr, t);
    return film_deficit_rate(&m->circ, C, dC_dt, u, tr->V_B);
}

void dea_rhs_states(const DeaModel *m, const DeaTrajectory *tr, double t, const double y[DEA_NODE],
                    double ydot[DEA_NODE])
{
    /* a two-term film: u, h1, h2 are adjacent and CVODE's */
    const double x = dea_trajectory_position(tr, t);
    ydot[ST_U] = deficit_rate(m, tr, t, x, y[ST_U]);
    qlv_history_rates(&m->prony, elastic_stress(m, x), &y[ST_H1], &ydot[ST_H1]);
}

void dea_energy_rates(const DeaModel *m, const DeaTrajectory *tr, double t, const double y[DEA_NODE],
                      double rates[DEA_NQUAD])
{
    const Electrical e = electrical_at(m, tr, t, y[ST_U]);
    rates[ST_EB - DEA_NODE] = tr->V_B * e.i_B;
    rates[ST_ERE - DEA_NODE] = m->circ.R_E * e.i_B * e.i_B;
    rates[ST_ERL - DEA_NODE] = e.V_DE * e.V_DE / m->circ.R_L;
    rates[ST_WEM - DEA_NODE] = -film_maxwell_force(&m->geom, e.q, e.x) * e.v;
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

void dea_rhs(const DeaModel *m, const DeaTrajectory *tr, double t, const double y[DEA_NSTATES],
             double ydot[DEA_NSTATES])
{
    const double x = dea_trajectory_position(tr, t);
    ydot[ST_U] = deficit_rate(m, tr, t, x, y[ST_U]);
    history_rates(m, elastic_stress(m, x), y, ydot);
    dea_energy_rates(m, tr, t, y, &ydot[DEA_NODE]);
}

void dea_jacobian(const DeaModel *m, const DeaTrajectory *tr, double t, const double y[DEA_NSTATES],
                  double J[DEA_NSTATES][DEA_NSTATES])
{
    const Electrical e = electrical_at(m, tr, t, y[ST_U]);
    const double di_du = -1.0 / (e.C * m->circ.R_E); /* and dq/du = 1 */

    for (int i = 0; i < DEA_NSTATES; ++i)
        for (int j = 0; j < DEA_NSTATES; ++j) J[i][j] = 0.0;
    J[ST_U][ST_U] = film_charge_rate_dq(&m->circ, e.C);
    for (int b = 0; b < m->prony.n; ++b) J[DEA_HISTORY_STATE[b]][DEA_HISTORY_STATE[b]] = -m->prony.nu[b];
    J[ST_EB][ST_U] = tr->V_B * di_du;
    J[ST_ERE][ST_U] = 2.0 * m->circ.R_E * e.i_B * di_du;
    J[ST_ERL][ST_U] = 2.0 * e.V_DE / (e.C * m->circ.R_L);
    /* F_em is quadratic in q: dF_em/dq = 2 F_em(q = 1) q */
    J[ST_WEM][ST_U] = -2.0 * film_maxwell_force(&m->geom, 1.0, e.x) * e.q * e.v;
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

void dea_state_nominals(const DeaModel *m, double nominal[DEA_NSTATES])
{
    const FilmGeometry *g = &m->geom;
    const double E = m->E_breakdown;
    nominal[ST_U] = g->eps * E * g->x_ref * g->lambda_p * g->y_ref;
    for (int b = 0; b < DEA_PRONY_TERMS; ++b) nominal[DEA_HISTORY_STATE[b]] = ogden_modulus_scale(&m->ogden);
    const double energy = 0.5 * g->eps * E * E * g->x_ref * g->y_ref * g->z_ref;
    for (int i = ST_EB; i <= ST_WEM; ++i) nominal[i] = energy;
    /* a nominal must be > 0 and finite (FMI 2.0.4, 3.2.2): the magnitude
     * limit of the parameters keeps each product finite, and a degenerate
     * product falls back to 1 as the standard asks for an unknown one */
    for (int i = 0; i < DEA_NSTATES; ++i)
        if (!(isfinite(nominal[i]) && nominal[i] > 0.0)) nominal[i] = 1.0;
}

/* ---- points, rates and outputs in the point form, with their partials ---- */

DeaPoint dea_point_on(const DeaTrajectory *tr, double t)
{
    return (DeaPoint){dea_trajectory_position(tr, t), dea_trajectory_velocity(tr, t), tr->a0, tr->V_B, tr->V_B};
}

void dea_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], double ydot[DEA_NSTATES])
{
    dea_rates_at_stress(m, p, elastic_stress(m, p->x), y, ydot);
}

void dea_rates_at_stress(const DeaModel *m, const DeaPoint *p, double sigma_e, const double y[DEA_NSTATES],
                         double ydot[DEA_NSTATES])
{
    /* the same operations as dea_rhs on a trajectory, plus the drive of a
     * V_B that differs from V_ref (zero on a trajectory) */
    const double C = film_capacitance(&m->geom, p->x);
    const double dC_dt = film_capacitance_dx(&m->geom, p->x) * p->v;
    ydot[ST_U] = film_deficit_rate(&m->circ, C, dC_dt, y[ST_U], p->V_ref);
    if (p->V_B != p->V_ref) ydot[ST_U] += (p->V_B - p->V_ref) / m->circ.R_E;
    history_rates(m, sigma_e, y, ydot);
    const double q = film_charge_from_deficit(&m->circ, y[ST_U], C, p->V_ref);
    const double V_DE = q / C;
    const double i_B = film_deficit_current(&m->circ, C, p->V_B, y[ST_U], C, p->V_ref);
    ydot[ST_EB] = p->V_B * i_B;
    ydot[ST_ERE] = m->circ.R_E * i_B * i_B;
    ydot[ST_ERL] = V_DE * V_DE / m->circ.R_L;
    ydot[ST_WEM] = -film_maxwell_force(&m->geom, q, p->x) * p->v;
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
    e.d2C = (m->cap_k - 1.0) * e.dC / p->x; /* C = c x^k: C'' = (k - 1) C'/x */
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

void dea_rates_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES],
                        double J[DEA_NSTATES][DEA_NSTATES], double Jin[DEA_NSTATES][DEA_NINPUTS])
{
    for (int i = 0; i < DEA_NSTATES; ++i) {
        for (int j = 0; j < DEA_NSTATES; ++j) J[i][j] = 0.0;
        for (int k = 0; k < DEA_NINPUTS; ++k) Jin[i][k] = 0.0;
    }
    const FilmCircuit *c = &m->circ;
    const ElectricalPartials e = electrical_partials(m, p, y[ST_U]);
    const double g = 1.0 / c->R_E + 1.0 / c->R_L, k = film_divider(c);
    /* du/dt = (V_B - V_ref)/R_E - u g / C - k V_ref C' v (eq. 4, deficit form) */
    J[ST_U][ST_U] = film_charge_rate_dq(c, e.C);
    Jin[ST_U][IN_V_B] = 1.0 / c->R_E;
    Jin[ST_U][IN_X] = y[ST_U] * g * e.dC / (e.C * e.C) - k * p->V_ref * e.d2C * p->v;
    Jin[ST_U][IN_V] = -k * p->V_ref * e.dC;
    /* dh_i/dt = -nu_i (c_i sigma_e(x) + h_i) (eqs. 21-22) */
    const double lambda = film_stretch(&m->geom, p->x);
    const double dse_dx = ogden_stiffness_at(&m->ogden_film, lambda) / m->geom.x_ref;
    for (int b = 0; b < m->prony.n; ++b) {
        const int h = DEA_HISTORY_STATE[b];
        J[h][h] = -m->prony.nu[b];
        Jin[h][IN_X] = -m->prony.nu[b] * m->prony.c[b] * dse_dx;
    }
    /* the energy rates: V_B i, R_E i^2, V_DE^2 / R_L, -F_em v */
    J[ST_EB][ST_U] = p->V_B * e.di_du;
    Jin[ST_EB][IN_X] = p->V_B * e.di_dx;
    Jin[ST_EB][IN_V_B] = e.i + p->V_B / c->R_E;
    J[ST_ERE][ST_U] = 2.0 * c->R_E * e.i * e.di_du;
    Jin[ST_ERE][IN_X] = 2.0 * c->R_E * e.i * e.di_dx;
    Jin[ST_ERE][IN_V_B] = 2.0 * e.i;
    J[ST_ERL][ST_U] = 2.0 * e.V * e.dV_du / c->R_L;
    Jin[ST_ERL][IN_X] = 2.0 * e.V * e.dV_dx / c->R_L;
    J[ST_WEM][ST_U] = -e.dF_du * p->v;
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
