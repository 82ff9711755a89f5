#include "film_electrical.h"

double film_stretch(const FilmGeometry *g, double x) { return x / g->x_ref; }

double film_thickness(const FilmGeometry *g, double x)
{
    /* incompressibility: lambda_x lambda_y lambda_z = 1 */
    return g->z_ref / (film_stretch(g, x) * g->lambda_p);
}

double film_cross_section(const FilmGeometry *g, double x)
{
    return g->z_ref * g->y_ref / film_stretch(g, x);
}

double film_capacitance(const FilmGeometry *g, double x)
{
    /* y_p = lambda_p y' is the prestretched width (seed-notes, eq. 2) */
    const double y_p = g->lambda_p * g->y_ref;
    return g->eps * y_p * g->lambda_p * x * x / (g->z_ref * g->x_ref);
}

double film_capacitance_dx(const FilmGeometry *g, double x)
{
    return 2.0 * film_capacitance(g, x) / x;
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
    const double y_p = g->lambda_p * g->y_ref;
    return -g->x_ref * g->z_ref * q * q / (g->eps * g->lambda_p * y_p * x * x * x);
}

double film_electrostatic_energy(double C, double q) { return 0.5 * q * q / C; }
