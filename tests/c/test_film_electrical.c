/* Film electrical subsystem against hand-worked values and identities. */
#include "check.h"
#include "film_electrical.h"

static const FilmGeometry G = {0.005, 0.0333, 0.0005, 3.0, VACUUM_PERMITTIVITY * 4.5, DEFORMATION_PURE_SHEAR};
static const FilmCircuit CIRC = {1e5, 2e11};
static double Q_FIXED = 3e-6;

static double capacitance_of(double x) { return film_capacitance(&G, x); }

static double energy_at_fixed_charge(double x)
{
    return film_electrostatic_energy(film_capacitance(&G, x), Q_FIXED);
}

/* eqs. (1)-(3) by hand, as eps area / thickness, and incompressibility */
static void the_capacitance_is_eq2_and_eq3_and_the_volume_is_kept(void)
{
    const double x = 0.014;
    /* eq. (2) by hand: eps y_p lambda_p x^2 / (z' x') */
    const double C_hand = 8.8541878128e-12 * 4.5 * (3.0 * 0.0333) * 3.0 * x * x / (0.0005 * 0.005);
    CHECK_CLOSE(film_capacitance(&G, x), C_hand, 1e-15, 0.0);
    /* eq. (3): C = C(x') (x / x')^2 */
    CHECK_CLOSE(film_capacitance(&G, x), film_capacitance(&G, G.x_ref) * (x / G.x_ref) * (x / G.x_ref),
                1e-14, 0.0);
    /* C = eps * area / thickness in the current configuration */
    const double area = x * G.lambda_p * G.y_ref;
    CHECK_CLOSE(film_capacitance(&G, x), G.eps * area / film_thickness(&G, x), 1e-14, 0.0);
    /* incompressibility: volume conserved */
    CHECK_CLOSE(area * film_thickness(&G, x), G.x_ref * G.y_ref * G.z_ref, 1e-14, 0.0);
    CHECK_CLOSE(film_capacitance_dx(&G, x), CENTRAL_DIFF(capacitance_of, x, 1e-7), 1e-8, 0.0);
}

/* eq. (4): the steady charge, the discharge, and the deficit form with q = u + k C V_B */
static void the_charge_rate_is_eq4_in_both_forms(void)
{
    const double x = 0.014;
    /* eq. (4): the steady charge makes dq/dt vanish; zero voltage discharges */
    const double C = film_capacitance(&G, x);
    const double q_ss = film_steady_charge(&CIRC, C, 4000.0);
    CHECK_CLOSE(film_charge_rate(&CIRC, C, q_ss, 4000.0), 0.0, 0.0, 1e-12 * 4000.0 / CIRC.R_E);
    CHECK(film_charge_rate(&CIRC, C, q_ss, 0.0) < 0.0);
    CHECK_CLOSE(film_charge_rate(&CIRC, C, 0.0, 4000.0), 4000.0 / CIRC.R_E, 1e-15, 0.0);
    CHECK_CLOSE(film_charge_rate_dq(&CIRC, C), -(1.0 / CIRC.R_E + 1.0 / CIRC.R_L) / C, 1e-15, 0.0);
    /* the charge-deficit form is eq. (4) with q = u + k C V_B */
    const double u = 3e-9, dC_dt = 4e-8, Vb = 4000.0, k = film_divider(&CIRC);
    const double q_of_u = film_charge_from_deficit(&CIRC, u, C, Vb);
    CHECK_CLOSE(q_of_u, u + k * C * Vb, 1e-15, 0.0);
    CHECK_CLOSE(film_deficit_rate(&CIRC, C, dC_dt, u, Vb) + k * Vb * dC_dt,
                film_charge_rate(&CIRC, C, q_of_u, Vb), 1e-9, 0.0);
    CHECK_CLOSE(film_deficit_current(&CIRC, C, Vb, u, C, Vb),
                film_source_current(&CIRC, Vb, q_of_u / C), 1e-6, 0.0);
    CHECK_CLOSE(film_divider(&CIRC) + film_divider_complement(&CIRC), 1.0, 1e-15, 0.0);
    /* off the reference configuration it is still (V_B - q/C) / R_E */
    const double C2 = film_capacitance(&G, 0.02);
    CHECK_CLOSE(film_deficit_current(&CIRC, C2, 1000.0, u, C, Vb),
                film_source_current(&CIRC, 1000.0, q_of_u / C2), 1e-12, 0.0);
    /* source current through R_E */
    CHECK_CLOSE(film_source_current(&CIRC, 4000.0, 3000.0), 1000.0 / 1e5, 1e-15, 0.0);
}

/* eq. (7) against eqs. (5)-(6) and the energy's derivative at fixed charge */
static void the_maxwell_force_is_eq7_and_the_virtual_work_of_the_stored_energy(void)
{
    const double x = 0.014, C = film_capacitance(&G, x);
    /* eq. (7) equals eq. (5)-(6): -eps E^2 times the cross-section z y_p */
    const double q = 2.5e-6, V = q / C, E = V / film_thickness(&G, x);
    CHECK_CLOSE(film_maxwell_force(&G, q, x), -G.eps * E * E * film_cross_section(&G, x), 1e-14, 0.0);
    CHECK_CLOSE(film_cross_section(&G, x), film_thickness(&G, x) * G.lambda_p * G.y_ref, 1e-14, 0.0);
    /* and the virtual work of the stored energy at fixed charge */
    Q_FIXED = q;
    CHECK_CLOSE(film_maxwell_force(&G, q, x), CENTRAL_DIFF(energy_at_fixed_charge, x, 1e-7), 1e-7, 0.0);
    CHECK(film_maxwell_force(&G, q, x) < 0.0);
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(the_capacitance_is_eq2_and_eq3_and_the_volume_is_kept),
        CASE(the_charge_rate_is_eq4_in_both_forms),
        CASE(the_maxwell_force_is_eq7_and_the_virtual_work_of_the_stored_energy),
    };
    return run_cases("film_electrical", CASES, N_CASES(CASES), argc, argv);
}
