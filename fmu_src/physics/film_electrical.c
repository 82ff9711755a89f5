#include "film_electrical.h"

#include <math.h>

double film_stretch(const FilmGeometry *g, double x) { return x / g->x_ref; }

double film_capacitance_exponent(const FilmGeometry *g)
{
    return g->mode == DEFORMATION_UNIAXIAL ? 1.0 : g->mode == DEFORMATION_EQUIBIAXIAL ? 4.0 : 2.0;
}

double film_thickness(const FilmGeometry *g, double x)
{
    /* incompressibility: lambda_x lambda_y lambda_z = 1 */
    const double lambda = film_stretch(g, x);
    switch (g->mode) {
    case DEFORMATION_UNIAXIAL: return g->z_ref / sqrt(lambda);
    case DEFORMATION_EQUIBIAXIAL: return g->z_ref / (lambda * lambda);
    default: return g->z_ref / (lambda * g->lambda_p);
    }
}

double film_cross_section(const FilmGeometry *g, double x)
{
    return g->z_ref * g->y_ref / film_stretch(g, x);
}

double film_capacitance(const FilmGeometry *g, double x)
{
    if (g->mode == DEFORMATION_PURE_SHEAR) { /* the seed's film, the common case first */
        /* y_p = lambda_p y' is the prestretched width (seed-notes, eq. 2) */
        const double y_p = g->lambda_p * g->y_ref;
        return g->eps * y_p * g->lambda_p * x * x / (g->z_ref * g->x_ref);
    }
    if (g->mode == DEFORMATION_UNIAXIAL) /* eps x (y'/sqrt(lambda)) / (z'/sqrt(lambda)) */
        return g->eps * g->y_ref * x / g->z_ref;
    const double lambda = film_stretch(g, x); /* equibiaxial: eps x (lambda y') / (z'/lambda^2) */
    return g->eps * g->y_ref * x * (lambda * lambda * lambda) / g->z_ref;
}

double film_capacitance_dx(const FilmGeometry *g, double x)
{
    if (g->mode == DEFORMATION_PURE_SHEAR) return 2.0 * film_capacitance(g, x) / x;
    return film_capacitance_exponent(g) * film_capacitance(g, x) / x;
}

double film_charge_rate(const FilmCircuit *c, double C, double q, double V_B)
{
    return V_B / c->R_E - q / C * (1.0 / c->R_E + 1.0 / c->R_L);
}

double film_charge_rate_dq(const FilmCircuit *c, double C)
{
    return -(1.0 / c->R_E + 1.0 / c->R_L) / C;
}

double film_steady_charge(const FilmCircuit *c, double C, double V_B)
{
    /* R_E and R_L form a divider: the film sits at V_B R_L / (R_E + R_L) */
    return C * V_B * c->R_L / (c->R_E + c->R_L);
}

double film_source_current(const FilmCircuit *c, double V_B, double V_DE)
{
    return (V_B - V_DE) / c->R_E;
}

double film_maxwell_force(const FilmGeometry *g, double q, double x)
{
    /* the coefficient first, then q twice: q^2 alone can overflow where the
     * force does not (a large capacitance) */
    double per_q2;
    if (g->mode == DEFORMATION_PURE_SHEAR) {
        const double y_p = g->lambda_p * g->y_ref;
        per_q2 = g->x_ref * g->z_ref / (g->eps * g->lambda_p * y_p * x * x * x);
    } else {
        per_q2 = 0.5 * film_capacitance_exponent(g) / (film_capacitance(g, x) * x);
    }
    return -(per_q2 * q) * q;
}

/* (q / C) q rather than q^2 / C, for the same reason */
double film_electrostatic_energy(double C, double q) { return 0.5 * (q / C) * q; }

double film_divider(const FilmCircuit *c) { return c->R_L / (c->R_E + c->R_L); }

double film_divider_complement(const FilmCircuit *c) { return c->R_E / (c->R_E + c->R_L); }

double film_charge_from_deficit(const FilmCircuit *c, double u, double C_ref, double V_ref)
{
    return u + film_divider(c) * C_ref * V_ref;
}

double film_deficit_rate(const FilmCircuit *c, double C, double dC_dt, double u, double V_B)
{
    return -u / C * (1.0 / c->R_E + 1.0 / c->R_L) - film_divider(c) * V_B * dC_dt;
}

double film_deficit_current(const FilmCircuit *c, double C, double V_B, double u, double C_ref,
                            double V_ref)
{
    /* V_DE = u/C + (1 - kappa) V_ref C_ref / C with kappa = 1 - k; grouping
     * V_B - V_ref C_ref / C first makes it vanish exactly at the reference */
    const double r = V_ref * (C_ref / C);
    return ((V_B - r) + film_divider_complement(c) * r - u / C) / c->R_E;
}
