/* Film electrical subsystem of the seed (eqs. 1-4, 6-7): the electrode-coated
 * film as a planar capacitor whose capacitance depends on the actuator length,
 * charged by an ideal source through the electrode resistance R_E, with the
 * leakage resistance R_L across the film.  Pure functions over plain structs. */
#ifndef FILM_ELECTRICAL_H
#define FILM_ELECTRICAL_H

#include "film_qlv.h"

#define VACUUM_PERMITTIVITY 8.8541878128e-12 /* F/m */

/* The film's geometry.  The seed's film is in pure shear: its width held at
 * lambda_p y', its thickness z'/(lambda lambda_p).  As a material test
 * specimen it may also be stretched uniaxially (width and thickness
 * y'/sqrt(lambda), z'/sqrt(lambda)) or equibiaxially (width lambda y',
 * thickness z'/lambda^2), lambda_p = 1.  With the electrodes over its whole
 * face the capacitance eps x width / thickness is then C(x') lambda^k with
 * k = 2 (pure shear, eq. 3), 1 (uniaxial) or 4 (equibiaxial). */
typedef struct {
    double x_ref;    /* unstretched length x' (m) */
    double y_ref;    /* unstretched width y' (m) */
    double z_ref;    /* unstretched thickness z' (m) */
    double lambda_p; /* width prestretch (1) */
    double eps;      /* absolute permittivity eps0 * eps_r (F/m) */
    Deformation mode;
} FilmGeometry;

/* k of C ~ x^k: 2, 1 or 4. */
double film_capacitance_exponent(const FilmGeometry *g);

typedef struct {
    double R_E; /* electrode resistance, in series with the film (Ohm) */
    double R_L; /* leakage resistance, across the film (Ohm) */
} FilmCircuit;

/* Stretch along x, eq. (1). */
double film_stretch(const FilmGeometry *g, double x);
/* Current thickness z = z' / (lambda lambda_p), eq. (1) (z' lambda^-b off
 * pure shear, deformation_thinning). */
double film_thickness(const FilmGeometry *g, double x);
/* Current cross-section normal to x, z * y_p = z' y' / lambda (eq. 23). */
double film_cross_section(const FilmGeometry *g, double x);
/* Capacitance C = eps y_p lambda_p x^2 / (z' x'), eq. (2). */
double film_capacitance(const FilmGeometry *g, double x);
/* dC/dx = k C / x. */
double film_capacitance_dx(const FilmGeometry *g, double x);
/* Charge rate dq/dt = V_B/R_E - q/C (1/R_E + 1/R_L), eq. (4). */
double film_charge_rate(const FilmCircuit *c, double C, double q, double V_B);
/* d(dq/dt)/dq, for the Jacobian. */
double film_charge_rate_dq(const FilmCircuit *c, double C);
/* Steady-state charge of eq. (4) at fixed x: q = C V_B R_L / (R_E + R_L). */
double film_steady_charge(const FilmCircuit *c, double C, double V_B);
/* Charge-deficit form of eq. (4).  The charge sits within a hair of its
 * quasi-static value q_ss = k C(x) V_B, k = R_L / (R_E + R_L); the source
 * current is proportional to the hair.  Carrying the deficit u = q - q_ss as
 * the state, instead of q, keeps the current accurate to the solver's
 * relative tolerance (with q itself, i_B is the difference of two numbers
 * a million times larger).  Substituting q = u + k C V_B into eq. (4):
 *   du/dt = -u / C (1/R_E + 1/R_L) - k V_B dC/dt.                          */
double film_divider(const FilmCircuit *c);            /* k = R_L / (R_E + R_L) */
double film_divider_complement(const FilmCircuit *c); /* 1 - k = R_E / (R_E + R_L), without cancellation */
/* Charge from the deficit u relative to the configuration (C_ref, V_ref). */
double film_charge_from_deficit(const FilmCircuit *c, double u, double C_ref, double V_ref);
/* du/dt at capacitance C changing at dC_dt, source V_B. */
double film_deficit_rate(const FilmCircuit *c, double C, double dC_dt, double u, double V_B);
/* Source current (V_B - V_DE) / R_E with V_DE = q / C, q from the deficit u
 * relative to (C_ref, V_ref); exact cancellation when C = C_ref, V_B = V_ref. */
double film_deficit_current(const FilmCircuit *c, double C, double V_B, double u, double C_ref,
                            double V_ref);

/* Source current i_B = (V_B - V_DE) / R_E. */
double film_source_current(const FilmCircuit *c, double V_B, double V_DE);
/* Maxwell force F_em = -x' z' q^2 / (eps lambda_p y_p x^3), eq. (7); negative.
 * In any deformation F_em = -(q^2 / 2) dC/dx / C^2 = -k q^2 / (2 C x). */
double film_maxwell_force(const FilmGeometry *g, double q, double x);
/* Stored electrostatic energy q^2 / (2 C). */
double film_electrostatic_energy(double C, double q);

#endif
