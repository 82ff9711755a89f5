/* Where the actuator's model holds (dea_domain.h): the parameters that
 * must hold together, the film's finite range, the positions and the
 * voltages the model accepts.  Every refusal names the value and the
 * allowed range. */
#include "dea_domain.h"

#include <float.h>
#include <math.h>
#include <stdio.h>

/* The film's law and deformation hold together: sum c_i <= 1 (eq. 14), a
 * stable elastic response (eq. 13), a prestretch and a frame only for the
 * seed's pure shear.  0, or -1 with the message. */
int dea_law_check(const DeaParams *p, char *msg, size_t msg_len)
{
    const OgdenParams ogden = dea_ogden_law(p);
    const PronyParams prony = dea_prony_law(p);
    if (qlv_law_check(&ogden, &prony, msg, msg_len) != 0) return -1;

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


int dea_domain_build(const DeaParams *p, DeaModel *m, char *msg, size_t msg_len)
{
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
