/* Quasi-linear viscoelastic film of the seed (eqs. 12-23): an Ogden elastic
 * response of up to three terms and a Prony reduced relaxation function of
 * up to four, with the hereditary integral carried by first-order states.
 * The seed uses two of each (the defaults); a film identified from lab
 * tests may need more.  Each law carries n, the terms in use: the loops run
 * to n, so that unused terms cost nothing.
 *
 * The elastic response is eq. (13) in the film's deformation: the seed's
 * pure shear (width held at lambda_p), or the uniaxial and equibiaxial
 * deformations of a material test specimen.  For an incompressible thin
 * membrane with principal stretches (lambda, lambda_2, lambda_3) and no
 * stress through the thickness, the Cauchy stress along the load is
 *   sigma_e = sum_k mu_k (lambda^alpha_k - lambda_3^alpha_k),
 * with lambda_3 = 1/(lambda lambda_p) in pure shear, lambda^-1/2 in
 * uniaxial tension and lambda^-2 in equibiaxial tension.
 *
 * State form (seed-notes): writing each Prony branch stress as
 *   sigma_2i = c_i sigma_e(lambda) + h_i,
 * eqs. (21)-(22) become dh_i/dt = -nu_i sigma_2i, which needs no velocity and
 * is exact for any stretch history; the total stress is
 *   sigma_ve = c0 sigma_e + sum sigma_2i = sigma_e + sum h_i.            */
#ifndef FILM_QLV_H
#define FILM_QLV_H

#include <stddef.h>

#define OGDEN_MAX_TERMS 3
#define PRONY_MAX_TERMS 4

typedef struct {
    int n;                         /* terms in use, 1..OGDEN_MAX_TERMS */
    double mu[OGDEN_MAX_TERMS];    /* Pa */
    double alpha[OGDEN_MAX_TERMS]; /* 1 */
} OgdenParams;

typedef struct {
    int n;                      /* terms in use, 0..PRONY_MAX_TERMS */
    double c[PRONY_MAX_TERMS];  /* 1, c0 = 1 - sum c_i */
    double nu[PRONY_MAX_TERMS]; /* 1/s */
} PronyParams;

/* The deformation the film undergoes as its length is stretched by lambda. */
typedef enum {
    DEFORMATION_PURE_SHEAR = 0, /* width held at lambda_p (the seed's film) */
    DEFORMATION_UNIAXIAL = 1,   /* width and thickness free: both lambda^-1/2 */
    DEFORMATION_EQUIBIAXIAL = 2 /* width stretched as the length: thickness lambda^-2 */
} Deformation;
#define DEFORMATION_COUNT 3

/* The Ogden law in a deformation at a fixed width prestretch lambda_p (1
 * unless pure shear): the powers lambda_p^-alpha_k, computed once, so that
 * eq. (13) at a stretch costs one logarithm and one exponential per term. */
typedef struct {
    OgdenParams law;
    Deformation mode;
    double lambda_p;
    double compression[OGDEN_MAX_TERMS]; /* lambda_p^-alpha_k */
} OgdenPrestretched;

/* The exponent of lambda in the thickness stretch lambda_3 (up to the
 * prestretch): 1 in pure shear, 1/2 uniaxial, 2 equibiaxial. */
double deformation_thinning(Deformation mode);
/* The law in any deformation (lambda_p is used in pure shear only). */
OgdenPrestretched ogden_in(const OgdenParams *p, Deformation mode, double lambda_p);
/* eqs. (13) and (17) at the prestretch: the same values as ogden_stress and
 * ogden_stiffness up to rounding. */
double ogden_stress_at(const OgdenPrestretched *o, double lambda);
double ogden_stiffness_at(const OgdenPrestretched *o, double lambda);

/* Elastic (instantaneous) Cauchy stress in x under pure shear, eq. (13). */
double ogden_stress(const OgdenParams *p, double lambda, double lambda_p);
/* K_e = d sigma_e / d lambda (eq. 17). */
double ogden_stiffness(const OgdenParams *p, double lambda, double lambda_p);
/* The same in any deformation (no cached powers: the fallback of the *_at forms). */
double ogden_stress_in(const OgdenParams *p, Deformation mode, double lambda, double lambda_p);
double ogden_stiffness_in(const OgdenParams *p, Deformation mode, double lambda, double lambda_p);
/* sum |mu_k|: the scale of the elastic stresses (eq. 13). */
double ogden_modulus_scale(const OgdenParams *p);
/* Equilibrium coefficient c0 = 1 - sum c_i (eq. 14). */
double prony_c0(const PronyParams *p);
/* Reduced relaxation function g(t), eq. (14), g(0) = 1. */
double prony_relaxation(const PronyParams *p, double t);
/* (History arrays hold p->n entries.) Rates of the hereditary states: dh_i/dt = -nu_i (c_i sigma_e + h_i). */
void qlv_history_rates(const PronyParams *p, double sigma_e, const double *h,
                       double *dh);
/* History of a film that has rested at sigma_e for ever: h_i = -c_i sigma_e
 * (stress c0 sigma_e); a film stretched the instant before has h_i = 0. */
void qlv_relaxed_history(const PronyParams *p, double sigma_e, double *h);
/* Viscoelastic stress sigma_ve = sigma_e + sum h_i (eqs. 20-21). */
double qlv_stress(const PronyParams *p, double sigma_e, const double *h);
/* Hereditary states over one interval of length dt in which sigma_e moves
 * linearly in time from sigma_from to sigma_to: the exact solution of
 * dh_i/dt = -nu_i (c_i sigma_e + h_i), h updated in place.  With sigma_e
 * sampled densely this is the recursive form of the hereditary integral
 * (eq. 19) that material-test fits use. */
void qlv_history_advance(const PronyParams *p, double sigma_from, double sigma_to, double dt, double *h);
/* The same with the decays exp(-nu_i dt) given (one interval cut into equal
 * substeps shares them). */
void qlv_history_advance_with(const PronyParams *p, const double *decay, double sigma_from, double sigma_to,
                              double dt, double *h);
/* Force from stress with the current cross-section z' y' / lambda, eq. (23). */
double qlv_force(double z_ref, double y_ref, double lambda, double sigma);

/* The law holds together: every Ogden term increasing and their sum
 * positive (a stable elastic response, eq. 13), sum c_i <= 1 (eq. 14).
 * 0, or -1 with a message naming the terms, their values and the allowed
 * range. */
int qlv_law_check(const OgdenParams *o, const PronyParams *p, char *msg, size_t msg_len);

#endif
