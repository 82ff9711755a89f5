/* Quasi-linear viscoelastic film of the seed (eqs. 12-23): a two-term Ogden
 * elastic response in pure shear and a two-term Prony reduced relaxation
 * function, with the hereditary integral carried by first-order states.
 *
 * State form (seed-notes): writing each Prony branch stress as
 *   sigma_2i = c_i sigma_e(lambda) + h_i,
 * eqs. (21)-(22) become dh_i/dt = -nu_i sigma_2i, which needs no velocity and
 * is exact for any stretch history; the total stress is
 *   sigma_ve = c0 sigma_e + sum sigma_2i = sigma_e + sum h_i.            */
#ifndef FILM_QLV_H
#define FILM_QLV_H

#define OGDEN_TERMS 2
#define PRONY_TERMS 2

typedef struct {
    double mu[OGDEN_TERMS];    /* Pa */
    double alpha[OGDEN_TERMS]; /* 1 */
} OgdenParams;

typedef struct {
    double c[PRONY_TERMS];  /* 1, c0 = 1 - sum c_i */
    double nu[PRONY_TERMS]; /* 1/s */
} PronyParams;

/* The Ogden law at a fixed width prestretch lambda_p: the powers
 * lambda_p^-alpha_k, computed once, so that eq. (13) at a stretch costs one
 * logarithm and one exponential per term. */
typedef struct {
    OgdenParams law;
    double lambda_p;
    double compression[OGDEN_TERMS]; /* lambda_p^-alpha_k */
} OgdenPrestretched;

OgdenPrestretched ogden_prestretch(const OgdenParams *p, double lambda_p);
/* eqs. (13) and (17) at the prestretch: the same values as ogden_stress and
 * ogden_stiffness up to rounding. */
double ogden_stress_at(const OgdenPrestretched *o, double lambda);
double ogden_stiffness_at(const OgdenPrestretched *o, double lambda);

/* Elastic (instantaneous) Cauchy stress in x under pure shear, eq. (13). */
double ogden_stress(const OgdenParams *p, double lambda, double lambda_p);
/* K_e = d sigma_e / d lambda (eq. 17). */
double ogden_stiffness(const OgdenParams *p, double lambda, double lambda_p);
/* Equilibrium coefficient c0 = 1 - sum c_i (eq. 14). */
double prony_c0(const PronyParams *p);
/* Reduced relaxation function g(t), eq. (14), g(0) = 1. */
double prony_relaxation(const PronyParams *p, double t);
/* Rates of the hereditary states: dh_i/dt = -nu_i (c_i sigma_e + h_i). */
void qlv_history_rates(const PronyParams *p, double sigma_e, const double h[PRONY_TERMS],
                       double dh[PRONY_TERMS]);
/* History of a film that has rested at sigma_e for ever: h_i = -c_i sigma_e
 * (stress c0 sigma_e); a film stretched the instant before has h_i = 0. */
void qlv_relaxed_history(const PronyParams *p, double sigma_e, double h[PRONY_TERMS]);
/* Viscoelastic stress sigma_ve = sigma_e + sum h_i (eqs. 20-21). */
double qlv_stress(double sigma_e, const double h[PRONY_TERMS]);
/* Force from stress with the current cross-section z' y' / lambda, eq. (23). */
double qlv_force(double z_ref, double y_ref, double lambda, double sigma);

#endif
