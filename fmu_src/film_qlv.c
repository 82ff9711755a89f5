#include "film_qlv.h"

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
