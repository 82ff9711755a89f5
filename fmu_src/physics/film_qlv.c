#include "film_qlv.h"

#include <float.h>
#include <math.h>

double ogden_stress(const OgdenParams *p, double lambda, double lambda_p)
{
    /* lambda^a and (lambda lambda_p)^-a through one logarithm each: the RHS
     * evaluates this at every solver iteration */
    const double ln_l = log(lambda), ln_llp = ln_l + log(lambda_p);
    double s = 0.0;
    for (int k = 0; k < OGDEN_TERMS; ++k) {
        const double a = p->alpha[k];
        s += p->mu[k] * (exp(a * ln_l) - exp(-a * ln_llp));
    }
    return s;
}

double ogden_stiffness(const OgdenParams *p, double lambda, double lambda_p)
{
    double k_e = 0.0;
    for (int k = 0; k < OGDEN_TERMS; ++k) {
        const double a = p->alpha[k];
        k_e += p->mu[k] * a * (pow(lambda, a - 1.0) + pow(lambda_p, -a) * pow(lambda, -a - 1.0));
    }
    return k_e;
}

OgdenPrestretched ogden_prestretch(const OgdenParams *p, double lambda_p)
{
    OgdenPrestretched o = {*p, lambda_p, {0.0}};
    for (int k = 0; k < OGDEN_TERMS; ++k) o.compression[k] = pow(lambda_p, -p->alpha[k]);
    return o;
}

/* lambda^alpha_k, and whether its reciprocal is representable: then
 * (lambda lambda_p)^-alpha_k = lambda_p^-alpha_k / lambda^alpha_k, one
 * exponential for both powers of the term. */
static int ogden_powers(const OgdenPrestretched *o, double ln_l, double power[OGDEN_TERMS])
{
    int ok = 1;
    for (int k = 0; k < OGDEN_TERMS; ++k) {
        power[k] = exp(o->law.alpha[k] * ln_l);
        ok &= power[k] >= DBL_MIN && power[k] <= DBL_MAX && o->compression[k] <= DBL_MAX;
    }
    return ok;
}

double ogden_stress_at(const OgdenPrestretched *o, double lambda)
{
    double power[OGDEN_TERMS];
    if (!ogden_powers(o, log(lambda), power)) return ogden_stress(&o->law, lambda, o->lambda_p);
    double s = 0.0;
    for (int k = 0; k < OGDEN_TERMS; ++k) s += o->law.mu[k] * (power[k] - o->compression[k] / power[k]);
    return s;
}

double ogden_stiffness_at(const OgdenPrestretched *o, double lambda)
{
    double power[OGDEN_TERMS];
    if (!ogden_powers(o, log(lambda), power)) return ogden_stiffness(&o->law, lambda, o->lambda_p);
    /* d/dlambda [lambda^a - lambda_p^-a lambda^-a] = a (lambda^a + lambda_p^-a lambda^-a) / lambda */
    double k_e = 0.0;
    for (int k = 0; k < OGDEN_TERMS; ++k)
        k_e += o->law.mu[k] * o->law.alpha[k] * (power[k] + o->compression[k] / power[k]);
    return k_e / lambda;
}

double prony_c0(const PronyParams *p)
{
    double c0 = 1.0;
    for (int i = 0; i < PRONY_TERMS; ++i) c0 -= p->c[i];
    return c0;
}

double prony_relaxation(const PronyParams *p, double t)
{
    double g = prony_c0(p);
    for (int i = 0; i < PRONY_TERMS; ++i) g += p->c[i] * exp(-p->nu[i] * t);
    return g;
}

void qlv_history_rates(const PronyParams *p, double sigma_e, const double h[PRONY_TERMS],
                       double dh[PRONY_TERMS])
{
    for (int i = 0; i < PRONY_TERMS; ++i) dh[i] = -p->nu[i] * (p->c[i] * sigma_e + h[i]);
}

void qlv_relaxed_history(const PronyParams *p, double sigma_e, double h[PRONY_TERMS])
{
    for (int i = 0; i < PRONY_TERMS; ++i) h[i] = -p->c[i] * sigma_e;
}

double qlv_stress(double sigma_e, const double h[PRONY_TERMS])
{
    double s = sigma_e;
    for (int i = 0; i < PRONY_TERMS; ++i) s += h[i];
    return s;
}

double qlv_force(double z_ref, double y_ref, double lambda, double sigma)
{
    return z_ref * y_ref / lambda * sigma;
}
