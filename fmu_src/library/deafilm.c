#include "deafilm.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "film_specimen.h"
#include "text.h"

int deafilm_abi_version(void) { return DEAFILM_ABI_VERSION; }
int deafilm_max_ogden_terms(void) { return OGDEN_MAX_TERMS; }
int deafilm_max_prony_terms(void) { return PRONY_MAX_TERMS; }

/* The law from the caller's arrays; the counts are checked before any
 * array is read. */
static int law_from(int n_ogden, const double *mu, const double *alpha, int n_prony, const double *c,
                    const double *nu, FilmLaw *law, char *msg, size_t msg_len)
{
    memset(law, 0, sizeof *law);
    if (n_ogden < 1 || n_ogden > OGDEN_MAX_TERMS) {
        snprintf(msg, msg_len, "Ogden terms = %d is out of range: allowed range is [1, %d]", n_ogden, OGDEN_MAX_TERMS);
        return -1;
    }
    if (n_prony < 0 || n_prony > PRONY_MAX_TERMS) {
        snprintf(msg, msg_len, "Prony terms = %d is out of range: allowed range is [0, %d]", n_prony, PRONY_MAX_TERMS);
        return -1;
    }
    law->ogden.n = n_ogden;
    law->prony.n = n_prony;
    for (int k = 0; k < n_ogden; ++k) law->ogden.mu[k] = mu[k], law->ogden.alpha[k] = alpha[k];
    for (int i = 0; i < n_prony; ++i) law->prony.c[i] = c[i], law->prony.nu[i] = nu[i];
    return 0;
}

int deafilm_specimen_run(int mode, double gauge_length, double area, double lambda_p, double stretch_step,
                         int n_ogden, const double *mu,
                         const double *alpha, int n_prony, const double *c, const double *nu, size_t n,
                         const double *t, const double *d, double *force, double *nominal_stress,
                         unsigned char *slack, char *msg, size_t msg_len)
{
    FilmLaw law;
    if (law_from(n_ogden, mu, alpha, n_prony, c, nu, &law, msg, msg_len) != 0) return -1;
    const SpecimenGeometry g = {(Deformation)mode, gauge_length, area, lambda_p};
    const SpecimenOutputs out = {force, nominal_stress, NULL, slack};
    return specimen_run_with_step(&g, &law, stretch_step > 0.0 ? stretch_step : SPECIMEN_STRETCH_STEP, n, t, d, &out,
                                  msg, msg_len);
}

int deafilm_elastic(int mode, double lambda_p, int n_ogden, const double *mu, const double *alpha, size_t n,
                    const double *lambda, double *sigma, double *stiffness, char *msg, size_t msg_len)
{
    FilmLaw law;
    if (law_from(n_ogden, mu, alpha, 0, NULL, NULL, &law, msg, msg_len) != 0) return -1;
    const SpecimenGeometry g = {(Deformation)mode, 1.0, 1.0, mode == DEFORMATION_PURE_SHEAR ? lambda_p : 1.0};
    if (specimen_check(&g, &law, msg, msg_len) != 0) return -1;
    const OgdenPrestretched o = ogden_in(&law.ogden, g.mode, g.lambda_p);
    for (size_t k = 0; k < n; ++k) {
        if (!(isfinite(lambda[k]) && lambda[k] > 0.0)) {
            snprintf(msg, msg_len, "stretch %zu = %s is out of range: allowed range is (0, inf)", k, TXT_NUM(lambda[k]));
            return -1;
        }
        sigma[k] = ogden_stress_at(&o, lambda[k]);
        stiffness[k] = ogden_stiffness_at(&o, lambda[k]);
    }
    return 0;
}
