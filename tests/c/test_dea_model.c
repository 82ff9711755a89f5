/* Assembly: parameter checks, initial state, RHS and its analytic Jacobian. */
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

static void check_jacobian(const DeaModel *m)
{
    const DeaTrajectory mv = {0.0, 0.02, 0.001, 0.0005, 3000.0};
    double yy[DEA_NSTATES] = {2e-9, -3e4, -1e4, 1e-3, 1e-4, 1e-8, 1e-5, -2e3, -5e2};
    double J[DEA_NSTATES][DEA_NSTATES];
    dea_jacobian(m, &mv, 0.3, yy, J);
    for (int j = 0; j < DEA_NSTATES; ++j) {
        double yp[DEA_NSTATES], ym[DEA_NSTATES], fp[DEA_NSTATES], fm[DEA_NSTATES];
        memcpy(yp, yy, sizeof yy);
        memcpy(ym, yy, sizeof yy);
        const double hj = 1e-6 * fabs(yy[j]);
        yp[j] += hj, ym[j] -= hj;
        dea_rhs(m, &mv, 0.3, yp, fp);
        dea_rhs(m, &mv, 0.3, ym, fm);
        for (int i = 0; i < DEA_NSTATES; ++i) {
            const double fd = (fp[i] - fm[i]) / (2.0 * hj);
            CHECK_CLOSE(J[i][j], fd, 1e-6, 1e-9 * fabs(J[i][i]) + 1e-300);
        }
    }
}

static int refused(DeaParams p, const char *needle)
{
    DeaModel m;
    char msg[512] = "";
    const int bad = dea_model_build(&p, &m, msg, sizeof msg) != 0;
    if (bad && !strstr(msg, needle)) fprintf(stderr, "message '%s' lacks '%s'\n", msg, needle);
    return bad && strstr(msg, needle) != NULL;
}

int main(void)
{
    DeaParams p = defaults();
    DeaModel m;
    char msg[512];
    CHECK(dea_model_build(&p, &m, msg, sizeof msg) == 0);

    /* one parameter's range is the variable table's (var_range_check), what
     * holds only together is the model's; both name value and allowed range */
    char rmsg[256];
    CHECK(var_range_check(RANGE_POSITIVE, "film.x_ref", -1.0, rmsg, sizeof rmsg) != 0 &&
          strstr(rmsg, "film.x_ref = -1 is out of range: allowed range is (0, inf)"));
    CHECK(var_range_check(RANGE_AT_LEAST_ONE, "film.lambda_p", 0.9, rmsg, sizeof rmsg) != 0 &&
          strstr(rmsg, "film.lambda_p = 0.9 is out of range: allowed range is [1, inf)"));
    CHECK(var_range_check(RANGE_POSITIVE, "prony.nu1", 0.0, rmsg, sizeof rmsg) != 0 && strstr(rmsg, "prony.nu1 = 0"));
    CHECK(var_range_check(RANGE_FRACTION, "prony.c2", -0.1, rmsg, sizeof rmsg) != 0 && strstr(rmsg, "prony.c2 = -0.1"));
    DeaParams b = p;
    b = p, b.prony.c1 = 0.7;
    CHECK(refused(b, "prony.c1 + prony.c2"));
    b = p, b.ogden.mu1 = -1.0;
    CHECK(refused(b, "ogden.mu1 * ogden.alpha1"));
    b = p, b.frame.r_s0 = 0.2;
    CHECK(refused(b, "frame.r_s0 = 0.2 m is out of range"));
    b = p, b.frame.enabled = 0, b.frame.r_s0 = 0.2;
    CHECK(dea_model_build(&b, &m, msg, sizeof msg) == 0); /* no frame, no reach */
    CHECK(dea_model_build(&p, &m, msg, sizeof msg) == 0);
    CHECK(dea_position_check(&m, 0.02, "x", msg, sizeof msg) == 0);
    CHECK(dea_position_check(&m, 0.0, "x", msg, sizeof msg) != 0 && strstr(msg, "x = 0 m"));
    CHECK(dea_position_check(&m, 0.2, "x", msg, sizeof msg) != 0 && strstr(msg, "reaches"));
    CHECK(dea_position_check(&m, NAN, "x", msg, sizeof msg) != 0);

    /* the domain: the usable reach, inside the film's finite range */
    CHECK(m.x_min > 0.0489 * 0 + (0.06 - 0.0489) && m.x_max < 0.06 + 0.0489);
    CHECK(m.film_x_min < m.x_min && m.film_x_max > m.x_max);
    /* the film's finite range: a power of eq. (13) reaches the limit at its ends */
    b = p, b.frame.enabled = 0;
    CHECK(dea_model_build(&b, &m, msg, sizeof msg) == 0);
    const double lam_hi = m.film_x_max / b.film.x_ref;
    const double top = fmax(b.ogden.mu1 * pow(lam_hi, b.ogden.alpha1), b.ogden.mu2 * pow(lam_hi, b.ogden.alpha2));
    CHECK(top <= DEA_MAGNITUDE_LIMIT * (1 + 1e-9) && top >= DEA_MAGNITUDE_LIMIT * 0.999);
    CHECK(dea_position_check(&m, 1e300, "x", msg, sizeof msg) != 0 && strstr(msg, "allowed range is ["));
    CHECK(dea_position_check(&m, 1e-300, "x", msg, sizeof msg) != 0 && strstr(msg, "lambda"));
    /* an exponent that overflows over the frame's reach names its bound */
    b = p, b.ogden.alpha2 = 500.0;
    CHECK(refused(b, "ogden.alpha2 = 500 is out of range: allowed range is [0, "));
    /* the Maxwell stress at breakdown bounds the permittivity */
    b = p, b.film.eps_r = 1e300;
    CHECK(refused(b, "film.eps_r = 1e+300 and film.E_breakdown"));
    /* the voltage limit: the Maxwell force, power and energy stay within 2^1000 */
    CHECK(dea_model_build(&p, &m, msg, sizeof msg) == 0);
    const double V_max = dea_voltage_limit(&m, 0.036);
    const double z36 = film_thickness(&m.geom, 0.036);
    const double per_v2 = fmax(m.geom.eps * m.geom.lambda_p * m.geom.y_ref / z36,
                               fmax(1.0 / m.circ.R_E, 0.5 * film_capacitance(&m.geom, 0.036)));
    CHECK_CLOSE(per_v2 * V_max * V_max, DEA_MAGNITUDE_LIMIT, 1e-12, 0.0);

    /* initial state: electrical steady state and a relaxed film */
    DeaInputs in = {4000.0, 0.02, 0.0, 0.0};
    double y[DEA_NSTATES], ydot[DEA_NSTATES];
    dea_initial_state(&m, &in, y);
    DeaTrajectory tr = {0.0, in.x, 0.0, 0.0, in.V_B};
    dea_rhs(&m, &tr, 0.0, y, ydot);
    CHECK(y[ST_U] == 0.0); /* steady state: no charge deficit */
    CHECK(ydot[ST_U] == 0.0);
    CHECK_CLOSE(ydot[ST_H1], 0.0, 0.0, 1e-9);
    CHECK_CLOSE(ydot[ST_H2], 0.0, 0.0, 1e-9);
    DeaOutputs o;
    const DeaChargeRef ref = {in.x, in.V_B};
    dea_outputs(&m, in.x, 0.0, in.V_B, y, &ref, &o);
    CHECK_CLOSE(o.q, film_capacitance(&m.geom, in.x) * 4000.0 * m.circ.R_L / (m.circ.R_E + m.circ.R_L), 1e-15, 0.0);
    CHECK_CLOSE(o.i_B, 4000.0 / (m.circ.R_E + m.circ.R_L), 1e-12, 0.0); /* leakage current */

    /* rebasing keeps the charge across a jump of x and V_B */
    double yr[DEA_NSTATES];
    memcpy(yr, y, sizeof y);
    const DeaChargeRef to = {0.03, 1000.0};
    dea_rebase_charge(&m, yr, &ref, &to);
    CHECK_CLOSE(dea_charge(&m, yr, &to), dea_charge(&m, y, &ref), 1e-15, 0.0);

    /* the deficit RHS is eq. (4) for q = u + k C V_B on a moving trajectory */
    DeaTrajectory moving = {0.0, 0.02, 0.002, 0.0, 3000.0};
    double yu[DEA_NSTATES] = {1e-9, 0, 0, 0, 0, 0, 0, 0, 0}, fu[DEA_NSTATES];
    dea_rhs(&m, &moving, 0.5, yu, fu);
    const double xt = dea_trajectory_position(&moving, 0.5), Ct = film_capacitance(&m.geom, xt);
    const double qt = yu[ST_U] + film_divider(&m.circ) * Ct * 3000.0;
    const double dq_eq4 = film_charge_rate(&m.circ, Ct, qt, 3000.0);
    const double dq_deficit = fu[ST_U] + film_divider(&m.circ) * 3000.0 * film_capacitance_dx(&m.geom, xt) * 0.002;
    CHECK_CLOSE(dq_deficit, dq_eq4, 1e-9, 0.0);
    CHECK_CLOSE(o.F_f, o.F_ve + o.F_em, 1e-15, 0.0);
    CHECK_CLOSE(o.F_a, o.F_f + o.F_s, 1e-15, 0.0);
    CHECK_CLOSE(o.V_DE, 4000.0 * m.circ.R_L / (m.circ.R_E + m.circ.R_L), 1e-14, 0.0);

    /* trajectory range includes the parabola's vertex */
    DeaTrajectory up = {1.0, 0.02, 0.01, -0.02, 0.0};
    double lo, hi;
    dea_trajectory_range(&up, 1.0, 2.0, &lo, &hi);
    CHECK_CLOSE(hi, 0.02 + 0.01 * 0.5 - 0.5 * 0.02 * 0.25, 1e-14, 0.0);
    CHECK_CLOSE(lo, 0.02, 1e-14, 0.0);

    /* analytic Jacobian against finite differences, on a moving trajectory:
     * the seed's two-term film, and one of four Prony terms */
    check_jacobian(&m);
    DeaParams p4 = defaults();
    p4.prony.c3 = 0.1, p4.prony.nu3 = 20.0, p4.prony.c4 = 0.05, p4.prony.nu4 = 0.002;
    DeaModel m4;
    CHECK(dea_model_build(&p4, &m4, msg, sizeof msg) == 0);
    CHECK(m4.all_solved && m4.prony.n == 4 && !m.all_solved && m.prony.n == 2);
    check_jacobian(&m4);
    /* a relaxed four-term film rests: every history's rate vanishes */
    double y4[DEA_NSTATES], f4[DEA_NSTATES];
    dea_initial_state(&m4, &in, y4);
    dea_rhs(&m4, &tr, 0.0, y4, f4);
    for (int b = 0; b < DEA_PRONY_TERMS; ++b) CHECK_CLOSE(f4[DEA_HISTORY_STATE[b]], 0.0, 0.0, 1e-9);
    CHECK(y4[ST_H4] != 0.0 && y[ST_H3] == 0.0 && y[ST_H4] == 0.0);
    return check_report("dea_model");
}
