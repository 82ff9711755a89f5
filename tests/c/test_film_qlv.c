/* QLV film: Ogden elastic response, Prony relaxation and the history states. */
#include "check.h"
#include "film_qlv.h"

static const OgdenParams OG = {2, {103800.0, 4.27}, {1.788, 6.696}};
static const PronyParams PR = {2, {0.397, 0.381}, {1.333, 0.0754}};
static const double LP = 3.0;

static double sigma_of(double lambda) { return ogden_stress(&OG, lambda, LP); }

/* eq. (13) by hand, zero at rest, and K_e = d sigma_e / d lambda */
static void the_ogden_stress_is_eq13_and_its_stiffness_its_derivative(void)
{
    /* eq. (13) by hand for one term */
    const OgdenParams one = {2, {1000.0, 0.0}, {2.0, 1.0}};
    CHECK_CLOSE(ogden_stress(&one, 2.0, 3.0), 1000.0 * (4.0 - 1.0 / 36.0), 1e-15, 0.0);
    /* no prestretch, no stretch: no stress */
    CHECK_CLOSE(ogden_stress(&OG, 1.0, 1.0), 0.0, 0.0, 1e-12);
    /* K_e = d sigma_e / d lambda */
    for (double lam = 1.5; lam < 8.0; lam += 0.75)
        CHECK_CLOSE(ogden_stiffness(&OG, lam, LP), CENTRAL_DIFF(sigma_of, lam, 1e-6), 1e-7, 0.0);
}

/* eq. (14): g(0) = 1, g(inf) = c0, and its value in between */
static void the_prony_relaxation_is_eq14(void)
{
    /* eq. (14): g(0) = 1, g(inf) = c0 */
    CHECK_CLOSE(prony_c0(&PR), 1.0 - 0.397 - 0.381, 1e-15, 0.0);
    CHECK_CLOSE(prony_relaxation(&PR, 0.0), 1.0, 1e-15, 0.0);
    CHECK_CLOSE(prony_relaxation(&PR, 1e6), prony_c0(&PR), 1e-15, 0.0);
    CHECK_CLOSE(prony_relaxation(&PR, 2.0),
                prony_c0(&PR) + 0.397 * exp(-1.333 * 2.0) + 0.381 * exp(-0.0754 * 2.0), 1e-15, 0.0);
}

/* a film at rest is relaxed: the history does not move */
static void a_relaxed_film_rests_at_c0_sigma_e(void)
{
    /* a film at rest is relaxed: the history does not move and the stress is c0 sigma_e */
    const double se = sigma_of(5.0);
    double h[PRONY_MAX_TERMS], dh[PRONY_MAX_TERMS];
    qlv_relaxed_history(&PR, se, h);
    qlv_history_rates(&PR, se, h, dh);
    CHECK_CLOSE(dh[0], 0.0, 0.0, 1e-12 * se);
    CHECK_CLOSE(dh[1], 0.0, 0.0, 1e-12 * se);
    CHECK_CLOSE(qlv_stress(&PR, se, h), prony_c0(&PR) * se, 1e-14, 0.0);
}

/* the history's closed form over a hold gives sigma_e g(t) */
static void a_step_relaxes_as_the_prony_function(void)
{
    const double se = sigma_of(5.0);
    double dh[PRONY_MAX_TERMS];
    /* step response: h(t) in closed form over a hold gives sigma_e g(t)
     * (integrate the linear history ODE exactly) */
    const double h0[PRONY_MAX_TERMS] = {0.0, 0.0};
    qlv_history_rates(&PR, se, h0, dh);
    CHECK_CLOSE(dh[0], -1.333 * 0.397 * se, 1e-15, 0.0);
    const double t = 3.0;
    double ht[PRONY_MAX_TERMS];
    for (int i = 0; i < PR.n; ++i) ht[i] = -PR.c[i] * se * (1.0 - exp(-PR.nu[i] * t));
    CHECK_CLOSE(qlv_stress(&PR, se, ht), se * prony_relaxation(&PR, t), 1e-14, 0.0);
}

/* eq. (23): F = z' y' sigma / lambda */
static void the_force_is_eq23(void)
{
    /* eq. (23): F = z' y' sigma / lambda */
    CHECK_CLOSE(qlv_force(5e-4, 0.0333, 4.0, 2e5), 5e-4 * 0.0333 * 2e5 / 4.0, 1e-15, 0.0);
}

/* The law holds together (eq. 13 stable, eq. 14 c0 >= 0), or the message
 * names the term, its value and the allowed range: the one check of the
 * actuator (dea_domain.c) and of the lab specimen (film_specimen.c). */
static void the_law_check_names_the_term_and_the_allowed_range(void)
{
    char msg[256] = "";
    CHECK(qlv_law_check(&OG, &PR, msg, sizeof msg) == 0);
    const OgdenParams unstable = {3, {103800.0, 4.27, -2.0}, {1.788, 6.696, 3.0}};
    CHECK(qlv_law_check(&unstable, &PR, msg, sizeof msg) != 0 &&
          strstr(msg, "ogden.mu3 * ogden.alpha3 = -6 is out of range: allowed range is [0, inf)"));
    const PronyParams over = {3, {0.5, 0.4, 0.2}, {1.0, 0.1, 0.01}};
    CHECK(qlv_law_check(&OG, &over, msg, sizeof msg) != 0 &&
          strstr(msg, "prony.c1 + prony.c2 + prony.c3 = 1.1 (c1 = 0.5, c2 = 0.4, c3 = 0.2)") &&
          strstr(msg, "allowed range is [0, 1]"));
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(the_ogden_stress_is_eq13_and_its_stiffness_its_derivative),
        CASE(the_prony_relaxation_is_eq14),
        CASE(a_relaxed_film_rests_at_c0_sigma_e),
        CASE(a_step_relaxes_as_the_prony_function),
        CASE(the_force_is_eq23),
        CASE(the_law_check_names_the_term_and_the_allowed_range),
    };
    return run_cases("film_qlv", CASES, N_CASES(CASES), argc, argv);
}
