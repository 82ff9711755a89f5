/* The actuator's assembly (dea_model.c) and its domain (dea_domain.c):
 * parameter checks, the domain, the initial state, the rates of eq. (4) and
 * their analytic partials. */
#include <string.h>

#include "check.h"
#include "dea_domain.h"
#include "var_table.h"

static DeaParams defaults(void)
{
    DeaParams p;
    memset(&p, 0, sizeof p);
    p.film.x_ref = 0.005, p.film.y_ref = 0.0333, p.film.z_ref = 0.0005, p.film.lambda_p = 3.0;
    p.film.eps_r = 4.5, p.film.m_eq = 2.7e-5, p.film.E_breakdown = 2.5e8, p.film.relaxed_at_start = 1;
    p.elec.R_E = 1e5, p.elec.R_L = 2e11;
    p.ogden.mu1 = 103800.0, p.ogden.alpha1 = 1.788, p.ogden.mu2 = 4.27, p.ogden.alpha2 = 6.696;
    p.prony.c1 = 0.397, p.prony.nu1 = 1.333, p.prony.c2 = 0.381, p.prony.nu2 = 0.0754;
    p.frame.enabled = 1, p.frame.r_c = 0.0489, p.frame.r_r = 0.06, p.frame.r_s0 = 0.0821;
    p.frame.K1 = 0.0172, p.frame.K2 = 0.0025, p.frame.K3 = 0.331, p.frame.m_s = 0.01;
    return p;
}

static DeaParams four_prony_terms(void)
{
    DeaParams p = defaults();
    p.prony.c3 = 0.1, p.prony.nu3 = 20.0, p.prony.c4 = 0.05, p.prony.nu4 = 0.002;
    return p;
}

static DeaModel built(DeaParams p)
{
    DeaModel m;
    char msg[512];
    const int ok = dea_model_build(&p, &m, msg, sizeof msg) == 0;
    CHECK(ok);
    if (!ok) fprintf(stderr, "%s\n", msg);
    return m;
}

static int refused(DeaParams p, const char *needle)
{
    DeaModel m;
    char msg[512] = "";
    const int bad = dea_model_build(&p, &m, msg, sizeof msg) != 0;
    if (bad && !strstr(msg, needle)) fprintf(stderr, "message '%s' lacks '%s'\n", msg, needle);
    return bad && strstr(msg, needle) != NULL;
}

/* One parameter's range is the variable table's (var_range_check), what
 * holds only together is the model's; both name value and allowed range. */
static void parameter_checks_name_the_value_and_the_allowed_range(void)
{
    char rmsg[256];
    CHECK(var_range_check(RANGE_POSITIVE, "film.x_ref", -1.0, rmsg, sizeof rmsg) != 0 &&
          strstr(rmsg, "film.x_ref = -1 is out of range: allowed range is (0, inf)"));
    CHECK(var_range_check(RANGE_AT_LEAST_ONE, "film.lambda_p", 0.9, rmsg, sizeof rmsg) != 0 &&
          strstr(rmsg, "film.lambda_p = 0.9 is out of range: allowed range is [1, inf)"));
    CHECK(var_range_check(RANGE_POSITIVE, "prony.nu1", 0.0, rmsg, sizeof rmsg) != 0 && strstr(rmsg, "prony.nu1 = 0"));
    CHECK(var_range_check(RANGE_FRACTION, "prony.c2", -0.1, rmsg, sizeof rmsg) != 0 && strstr(rmsg, "prony.c2 = -0.1"));
    DeaParams b = defaults();
    b.prony.c1 = 0.7;
    CHECK(refused(b, "prony.c1 + prony.c2"));
    b = defaults(), b.ogden.mu1 = -1.0;
    CHECK(refused(b, "ogden.mu1 * ogden.alpha1"));
    b = defaults(), b.frame.r_s0 = 0.2;
    CHECK(refused(b, "frame.r_s0 = 0.2 m is out of range"));
    b = defaults(), b.frame.enabled = 0, b.frame.r_s0 = 0.2;
    built(b); /* no frame, no reach */
    /* an exponent that overflows over the frame's reach names its bound */
    b = defaults(), b.ogden.alpha2 = 500.0;
    CHECK(refused(b, "ogden.alpha2 = 500 is out of range: allowed range is [0, "));
    /* the Maxwell stress at breakdown bounds the permittivity */
    b = defaults(), b.film.eps_r = 1e300;
    CHECK(refused(b, "film.eps_r = 1e+300 and film.E_breakdown"));
}

/* The domain: the frame's usable reach, inside the film's finite range. */
static void positions_outside_the_domain_are_refused_with_the_reason(void)
{
    const DeaModel m = built(defaults());
    char msg[512];
    CHECK(dea_position_check(&m, 0.02, "x", msg, sizeof msg) == 0);
    CHECK(dea_position_check(&m, 0.0, "x", msg, sizeof msg) != 0 && strstr(msg, "x = 0 m"));
    CHECK(dea_position_check(&m, 0.2, "x", msg, sizeof msg) != 0 && strstr(msg, "reaches"));
    CHECK(dea_position_check(&m, NAN, "x", msg, sizeof msg) != 0);
    CHECK(m.x_min > 0.06 - 0.0489 && m.x_max < 0.06 + 0.0489);
    CHECK(m.film_x_min < m.x_min && m.film_x_max > m.x_max);
}

/* Without the frame the film's finite range is the domain: a power of
 * eq. (13) reaches the magnitude limit at its ends. */
static void the_films_finite_range_ends_where_a_power_of_eq13_reaches_the_limit(void)
{
    DeaParams b = defaults();
    b.frame.enabled = 0;
    const DeaModel m = built(b);
    char msg[512];
    const double lam_hi = m.film_x_max / b.film.x_ref;
    const double top = fmax(b.ogden.mu1 * pow(lam_hi, b.ogden.alpha1), b.ogden.mu2 * pow(lam_hi, b.ogden.alpha2));
    CHECK(top <= DEA_MAGNITUDE_LIMIT * (1 + 1e-9) && top >= DEA_MAGNITUDE_LIMIT * 0.999);
    CHECK(dea_position_check(&m, 1e300, "x", msg, sizeof msg) != 0 && strstr(msg, "allowed range is ["));
    CHECK(dea_position_check(&m, 1e-300, "x", msg, sizeof msg) != 0 && strstr(msg, "lambda"));
}

/* The voltage limit: the Maxwell force, the power and the energy reach
 * 2^1000 together at the limit, the largest of them exactly. */
static void the_voltage_limit_is_where_the_largest_quantity_reaches_the_magnitude_limit(void)
{
    const DeaModel m = built(defaults());
    const double V_max = dea_voltage_limit(&m, 0.036);
    const double z36 = film_thickness(&m.geom, 0.036);
    const double per_v2 = fmax(m.geom.eps * m.geom.lambda_p * m.geom.y_ref / z36,
                               fmax(1.0 / m.circ.R_E, 0.5 * film_capacitance(&m.geom, 0.036)));
    CHECK_CLOSE(per_v2 * V_max * V_max, DEA_MAGNITUDE_LIMIT, 1e-12, 0.0);
}

/* The initial state: the electrical steady state (no deficit, the leakage
 * current) and a relaxed film (no history rate). */
static void the_initial_state_is_the_electrical_steady_state_of_a_relaxed_film(void)
{
    const DeaModel m = built(defaults());
    const DeaInputs in = {4000.0, 0.02, 0.0, 0.0};
    double y[DEA_NSTATES], ydot[DEA_NSTATES];
    dea_initial_state(&m, &in, y);
    const DeaPoint p = {in.x, 0.0, 0.0, in.V_B, in.V_B};
    dea_rates(&m, &p, y, ydot);
    CHECK(y[ST_U] == 0.0);
    CHECK(ydot[ST_U] == 0.0);
    CHECK_CLOSE(ydot[ST_H1], 0.0, 0.0, 1e-9);
    CHECK_CLOSE(ydot[ST_H2], 0.0, 0.0, 1e-9);
    DeaOutputs o;
    const DeaChargeRef ref = {in.x, in.V_B};
    dea_outputs(&m, in.x, 0.0, in.V_B, y, &ref, &o);
    const double divider = m.circ.R_L / (m.circ.R_E + m.circ.R_L);
    CHECK_CLOSE(o.q, film_capacitance(&m.geom, in.x) * 4000.0 * divider, 1e-15, 0.0);
    CHECK_CLOSE(o.i_B, 4000.0 / (m.circ.R_E + m.circ.R_L), 1e-12, 0.0);
    CHECK_CLOSE(o.V_DE, 4000.0 * divider, 1e-14, 0.0);
    CHECK_CLOSE(o.F_f, o.F_ve + o.F_em, 1e-15, 0.0);
    CHECK_CLOSE(o.F_a, o.F_f + o.F_s, 1e-15, 0.0);
}

/* Rebasing keeps the charge across a jump of x and V_B. */
static void rebasing_the_deficit_keeps_the_charge(void)
{
    const DeaModel m = built(defaults());
    double y[DEA_NSTATES] = {3e-9, 0, 0, 0, 0, 0, 0, 0, 0}, yr[DEA_NSTATES];
    memcpy(yr, y, sizeof y);
    const DeaChargeRef from = {0.02, 4000.0}, to = {0.03, 1000.0};
    dea_rebase_charge(&m, yr, &from, &to);
    CHECK_CLOSE(dea_charge(&m, yr, &to), dea_charge(&m, y, &from), 1e-15, 0.0);
}

/* The deficit's rate is eq. (4) for q = u + k C V_B on a moving trajectory,
 * and the solved and energy rates are dea_rates' own, bit for bit. */
static void the_deficit_rate_is_eq4_and_every_rate_is_one_formulation(void)
{
    const DeaModel m = built(defaults());
    const DeaTrajectory moving = {0.0, 0.02, 0.002, 0.0, 3000.0};
    const DeaPoint p = dea_point_on(&moving, 0.5);
    double yu[DEA_NSTATES] = {1e-9, -2e4, -5e3, 0, 0, 0, 0, 0, 0}, fu[DEA_NSTATES];
    dea_rates(&m, &p, yu, fu);
    const double Ct = film_capacitance(&m.geom, p.x);
    const double qt = yu[ST_U] + film_divider(&m.circ) * Ct * 3000.0;
    const double dq_eq4 = film_charge_rate(&m.circ, Ct, qt, 3000.0);
    const double dq_deficit = fu[ST_U] + film_divider(&m.circ) * 3000.0 * film_capacitance_dx(&m.geom, p.x) * 0.002;
    CHECK_CLOSE(dq_deficit, dq_eq4, 1e-9, 0.0);
    double solved[DEA_NODE], energies[DEA_NQUAD];
    dea_solved_rates(&m, &p, yu, solved);
    dea_energy_rates(&m, &p, yu, energies);
    for (int i = 0; i < DEA_NODE; ++i) CHECK(solved[i] == fu[i]);
    for (int i = 0; i < DEA_NQUAD; ++i) CHECK(energies[i] == fu[DEA_NODE + i]);
}

/* The trajectory's range includes the parabola's vertex. */
static void the_trajectorys_range_includes_its_vertex(void)
{
    const DeaTrajectory up = {1.0, 0.02, 0.01, -0.02, 0.0};
    double lo, hi;
    dea_trajectory_range(&up, 1.0, 2.0, &lo, &hi);
    CHECK_CLOSE(hi, 0.02 + 0.01 * 0.5 - 0.5 * 0.02 * 0.25, 1e-14, 0.0);
    CHECK_CLOSE(lo, 0.02, 1e-14, 0.0);
}

/* The analytic partials by the states against central differences of the
 * rates, at a moving point with V_B away from V_ref; dea_state_partials is
 * dea_rates_partials' by-state half. */
static void check_state_partials(const DeaModel *m)
{
    const DeaPoint p = {0.021, 0.001, 0.0005, 3000.0, 2500.0};
    double yy[DEA_NSTATES] = {2e-9, -3e4, -1e4, 1e-3, 1e-4, 1e-8, 1e-5, -2e3, -5e2};
    double J[DEA_NSTATES][DEA_NSTATES], J2[DEA_NSTATES][DEA_NSTATES], Jin[DEA_NSTATES][DEA_NINPUTS];
    dea_state_partials(m, &p, yy, J);
    dea_rates_partials(m, &p, yy, J2, Jin);
    CHECK(memcmp(J, J2, sizeof J) == 0);
    for (int j = 0; j < DEA_NSTATES; ++j) {
        double yp[DEA_NSTATES], ym[DEA_NSTATES], fp[DEA_NSTATES], fm[DEA_NSTATES];
        memcpy(yp, yy, sizeof yy);
        memcpy(ym, yy, sizeof yy);
        const double hj = 1e-6 * fabs(yy[j]);
        yp[j] += hj, ym[j] -= hj;
        dea_rates(m, &p, yp, fp);
        dea_rates(m, &p, ym, fm);
        for (int i = 0; i < DEA_NSTATES; ++i) {
            const double fd = (fp[i] - fm[i]) / (2.0 * hj);
            CHECK_CLOSE(J[i][j], fd, 1e-6, 1e-9 * fabs(J[i][i]) + 1e-300);
        }
    }
}

static void the_partials_by_the_states_match_central_differences(void)
{
    const DeaModel m = built(defaults()), m4 = built(four_prony_terms());
    CHECK(m4.all_solved && m4.prony.n == 4 && !m.all_solved && m.prony.n == 2);
    check_state_partials(&m);
    check_state_partials(&m4);
}

/* A relaxed four-term film rests: every history's rate vanishes. */
static void a_relaxed_four_term_film_rests(void)
{
    const DeaModel m = built(defaults()), m4 = built(four_prony_terms());
    const DeaInputs in = {4000.0, 0.02, 0.0, 0.0};
    double y[DEA_NSTATES], y4[DEA_NSTATES], f4[DEA_NSTATES];
    dea_initial_state(&m, &in, y);
    dea_initial_state(&m4, &in, y4);
    const DeaPoint p = {in.x, 0.0, 0.0, in.V_B, in.V_B};
    dea_rates(&m4, &p, y4, f4);
    for (int b = 0; b < DEA_PRONY_TERMS; ++b) CHECK_CLOSE(f4[DEA_HISTORY_STATE[b]], 0.0, 0.0, 1e-9);
    CHECK(y4[ST_H4] != 0.0 && y[ST_H3] == 0.0 && y[ST_H4] == 0.0);
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(parameter_checks_name_the_value_and_the_allowed_range),
        CASE(positions_outside_the_domain_are_refused_with_the_reason),
        CASE(the_films_finite_range_ends_where_a_power_of_eq13_reaches_the_limit),
        CASE(the_voltage_limit_is_where_the_largest_quantity_reaches_the_magnitude_limit),
        CASE(the_initial_state_is_the_electrical_steady_state_of_a_relaxed_film),
        CASE(rebasing_the_deficit_keeps_the_charge),
        CASE(the_deficit_rate_is_eq4_and_every_rate_is_one_formulation),
        CASE(the_trajectorys_range_includes_its_vertex),
        CASE(the_partials_by_the_states_match_central_differences),
        CASE(a_relaxed_four_term_film_rests),
    };
    return run_cases("dea_model", CASES, N_CASES(CASES), argc, argv);
}
