#include "film_qlv.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "text.h"

double deformation_thinning(Deformation mode)
{
    return mode == DEFORMATION_UNIAXIAL ? 0.5 : mode == DEFORMATION_EQUIBIAXIAL ? 2.0 : 1.0;
}

double ogden_stress_in(const OgdenParams *p, Deformation mode, double lambda, double lambda_p)
{
    /* lambda^a and lambda_3^a = (lambda^b lambda_p)^-a through one logarithm
     * each (lambda_p = 1 off pure shear, where b = 1) */
    const double b = deformation_thinning(mode), ln_l = log(lambda);
    const double ln_3 = b * ln_l + (mode == DEFORMATION_PURE_SHEAR ? log(lambda_p) : 0.0);
    double s = 0.0;
    for (int k = 0; k < p->n; ++k) {
        const double a = p->alpha[k];
        s += p->mu[k] * (exp(a * ln_l) - exp(-a * ln_3));
    }
    return s;
}

double ogden_stiffness_in(const OgdenParams *p, Deformation mode, double lambda, double lambda_p)
{
    /* d/dlambda [lambda^a - lambda_p^-a lambda^(-b a)] */
    const double b = deformation_thinning(mode), lp = mode == DEFORMATION_PURE_SHEAR ? lambda_p : 1.0;
    double k_e = 0.0;
    for (int k = 0; k < p->n; ++k) {
        const double a = p->alpha[k];
        k_e += p->mu[k] * a * (pow(lambda, a - 1.0) + b * pow(lp, -a) * pow(lambda, -a * b - 1.0));
    }
    return k_e;
}

double ogden_stress(const OgdenParams *p, double lambda, double lambda_p)
{
    return ogden_stress_in(p, DEFORMATION_PURE_SHEAR, lambda, lambda_p);
}

double ogden_stiffness(const OgdenParams *p, double lambda, double lambda_p)
{
    return ogden_stiffness_in(p, DEFORMATION_PURE_SHEAR, lambda, lambda_p);
}

OgdenPrestretched ogden_in(const OgdenParams *p, Deformation mode, double lambda_p)
{
    if (mode != DEFORMATION_PURE_SHEAR) lambda_p = 1.0; /* no width prestretch off pure shear */
    OgdenPrestretched o = {*p, mode, lambda_p, {0.0}};
    for (int k = 0; k < p->n; ++k) o.compression[k] = pow(lambda_p, -p->alpha[k]);
    return o;
}

/* lambda^alpha_k, and whether its reciprocal is representable: then
 * (lambda lambda_p)^-alpha_k = lambda_p^-alpha_k / lambda^alpha_k, one
 * exponential for both powers of the term. */
static inline int ogden_powers_n(const OgdenPrestretched *o, double ln_l, double power[OGDEN_MAX_TERMS], int n)
{
    int ok = 1;
    for (int k = 0; k < n; ++k) {
        power[k] = exp(o->law.alpha[k] * ln_l);
        ok &= power[k] >= DBL_MIN && power[k] <= DBL_MAX && o->compression[k] <= DBL_MAX;
    }
    return ok;
}

/* The loops of the hot functions take the seed's two terms as a constant
 * (unrolled by the compiler), any other count as it is: one formula, and
 * the default film pays nothing for the terms it does not use. */
#define WITH_TERMS(n, call) ((n) == 2 ? call(2) : call(n))

#if defined(__GNUC__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

static ALWAYS_INLINE int ogden_powers(const OgdenPrestretched *o, double ln_l, double power[OGDEN_MAX_TERMS])
{
#define POWERS(n) ogden_powers_n(o, ln_l, power, n)
    return WITH_TERMS(o->law.n, POWERS);
#undef POWERS
}

/* lambda_3^alpha_k from lambda^alpha_k: lambda_p^-a / lambda^a in pure
 * shear, lambda^-a/2 uniaxial, lambda^-2a equibiaxial (the square within
 * range: power in [2^-511, 2^511]). */
static int ogden_thickness_powers(const OgdenPrestretched *o, const double power[OGDEN_MAX_TERMS],
                                  double thick[OGDEN_MAX_TERMS])
{
    int ok = 1;
    for (int k = 0; k < o->law.n; ++k) {
        switch (o->mode) {
        case DEFORMATION_UNIAXIAL: thick[k] = 1.0 / sqrt(power[k]); break;
        case DEFORMATION_EQUIBIAXIAL:
            ok &= power[k] >= 0x1p-511 && power[k] <= 0x1p511;
            thick[k] = 1.0 / (power[k] * power[k]);
            break;
        default: thick[k] = o->compression[k] / power[k]; break;
        }
    }
    return ok;
}

static inline double pure_shear_stress(const OgdenPrestretched *o, const double power[OGDEN_MAX_TERMS], int n)
{
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += o->law.mu[k] * (power[k] - o->compression[k] / power[k]);
    return s;
}

double ogden_stress_at(const OgdenPrestretched *o, double lambda)
{
    if (o->mode == DEFORMATION_PURE_SHEAR) { /* the actuator's film: its arithmetic kept as it was */
        double power[OGDEN_MAX_TERMS];
        if (!ogden_powers(o, log(lambda), power)) return ogden_stress(&o->law, lambda, o->lambda_p);
#define SHEAR_STRESS(n) pure_shear_stress(o, power, n)
        return WITH_TERMS(o->law.n, SHEAR_STRESS);
#undef SHEAR_STRESS
    }
    double power[OGDEN_MAX_TERMS] = {0.0}, thick[OGDEN_MAX_TERMS];
    if (!ogden_powers(o, log(lambda), power) || !ogden_thickness_powers(o, power, thick))
        return ogden_stress_in(&o->law, o->mode, lambda, o->lambda_p);
    double s = 0.0;
    for (int k = 0; k < o->law.n; ++k) s += o->law.mu[k] * (power[k] - thick[k]);
    return s;
}

double ogden_stiffness_at(const OgdenPrestretched *o, double lambda)
{
    if (o->mode == DEFORMATION_PURE_SHEAR) { /* the actuator's film: its arithmetic kept as it was */
        double power[OGDEN_MAX_TERMS];
        if (!ogden_powers(o, log(lambda), power)) return ogden_stiffness(&o->law, lambda, o->lambda_p);
        /* d/dlambda [lambda^a - lambda_p^-a lambda^-a] = a (lambda^a + lambda_p^-a lambda^-a) / lambda */
        double k_e = 0.0;
        for (int k = 0; k < o->law.n; ++k)
            k_e += o->law.mu[k] * o->law.alpha[k] * (power[k] + o->compression[k] / power[k]);
        return k_e / lambda;
    }
    double power[OGDEN_MAX_TERMS] = {0.0}, thick[OGDEN_MAX_TERMS];
    if (!ogden_powers(o, log(lambda), power) || !ogden_thickness_powers(o, power, thick))
        return ogden_stiffness_in(&o->law, o->mode, lambda, o->lambda_p);
    /* d/dlambda [lambda^a - lambda^(-b a)] = a (lambda^a + b lambda^(-b a)) / lambda */
    const double b = deformation_thinning(o->mode);
    double k_e = 0.0;
    for (int k = 0; k < o->law.n; ++k) k_e += o->law.mu[k] * o->law.alpha[k] * (power[k] + b * thick[k]);
    return k_e / lambda;
}

double ogden_modulus_scale(const OgdenParams *p)
{
    double s = 0.0;
    for (int k = 0; k < p->n; ++k) s += fabs(p->mu[k]);
    return s;
}

double prony_c0(const PronyParams *p)
{
    double c0 = 1.0;
    for (int i = 0; i < p->n; ++i) c0 -= p->c[i];
    return c0;
}

double prony_relaxation(const PronyParams *p, double t)
{
    double g = prony_c0(p);
    for (int i = 0; i < p->n; ++i) g += p->c[i] * exp(-p->nu[i] * t);
    return g;
}

static inline void history_rates_n(const PronyParams *p, double sigma_e, const double *h, double *dh, int n)
{
    for (int i = 0; i < n; ++i) dh[i] = -p->nu[i] * (p->c[i] * sigma_e + h[i]);
}

void qlv_history_rates(const PronyParams *p, double sigma_e, const double *h,
                       double *dh)
{
#define RATES(n) history_rates_n(p, sigma_e, h, dh, n)
    WITH_TERMS(p->n, RATES);
#undef RATES
}

void qlv_relaxed_history(const PronyParams *p, double sigma_e, double *h)
{
    for (int i = 0; i < p->n; ++i) h[i] = -p->c[i] * sigma_e;
}

static inline double stress_n(double sigma_e, const double *h, int n)
{
    double s = sigma_e;
    for (int i = 0; i < n; ++i) s += h[i];
    return s;
}

double qlv_stress(const PronyParams *p, double sigma_e, const double *h)
{
#define STRESS(n) stress_n(sigma_e, h, n)
    return WITH_TERMS(p->n, STRESS);
#undef STRESS
}

void qlv_history_advance_with(const PronyParams *p, const double *decay, double sigma_from, double sigma_to,
                              double dt, double *h)
{
    /* sigma_e = s0 + s' tau: the particular solution h_p = -c (sigma_e - s'/nu),
     * and h - h_p decays as exp(-nu tau) */
    const double slope = dt > 0.0 ? (sigma_to - sigma_from) / dt : 0.0;
    for (int i = 0; i < p->n; ++i) {
        const double c = p->c[i];
        const double lag = c * slope / p->nu[i]; /* h_p = -c sigma_e + lag */
        h[i] = decay[i] * (h[i] + c * sigma_from - lag) - c * sigma_to + lag;
    }
}

void qlv_history_advance(const PronyParams *p, double sigma_from, double sigma_to, double dt, double *h)
{
    double decay[PRONY_MAX_TERMS];
    for (int i = 0; i < p->n; ++i) decay[i] = exp(-p->nu[i] * dt);
    qlv_history_advance_with(p, decay, sigma_from, sigma_to, dt, h);
}

double qlv_force(double z_ref, double y_ref, double lambda, double sigma)
{
    return z_ref * y_ref / lambda * sigma;
}

int qlv_law_check(const OgdenParams *o, const PronyParams *p, char *msg, size_t msg_len)
{
    /* eq. (13) is a stable (increasing) elastic response when every term is */
    double stable = 0.0;
    for (int k = 0; k < o->n; ++k) {
        const double ma = o->mu[k] * o->alpha[k];
        if (!(isfinite(o->mu[k]) && isfinite(o->alpha[k]) && ma >= 0.0)) {
            snprintf(msg, msg_len,
                     "ogden.mu%d * ogden.alpha%d = %s is out of range: allowed range is [0, inf), each term "
                     "increasing for a stable elastic response (eq. 13)", k + 1, k + 1, TXT_NUM(ma));
            return -1;
        }
        stable += ma;
    }
    if (!(stable > 0.0)) {
        snprintf(msg, msg_len, "the sum of ogden.mu_k * ogden.alpha_k = %s is out of range: allowed range is (0, inf) "
                 "for a stable elastic response (eq. 13)", TXT_NUM(stable));
        return -1;
    }
    /* eq. (14): c0 = 1 - sum c_i >= 0 */
    double c_sum = 0.0;
    for (int i = 0; i < p->n; ++i) c_sum += p->c[i];
    if (!(c_sum <= 1.0)) {
        char names[96] = "", values[160] = "";
        for (int i = 0; i < p->n; ++i) {
            const size_t a = strlen(names), b = strlen(values);
            snprintf(names + a, sizeof names - a, "%sprony.c%d", i ? " + " : "", i + 1);
            snprintf(values + b, sizeof values - b, "%sc%d = %s", i ? ", " : "", i + 1, TXT_NUM(p->c[i]));
        }
        snprintf(msg, msg_len, "%s = %s (%s) is out of range: allowed range is [0, 1], so that c0 = 1 - sum c_i >= 0 "
                 "(eq. 14)", names, TXT_NUM(c_sum), values);
        return -1;
    }
    return 0;
}

