/* The platform set free (load_model.c): the equation of motion against its
 * own terms, the impact (restitution and the energy it loses), coming to
 * rest, the release, and the analytic Jacobian against central differences
 * of the rates. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "load_model.h"

static LoadParams defaults(void)
{
    LoadParams p;
    memset(&p, 0, sizeof p);
    DeaParams *f = &p.film;
    f->film.x_ref = 0.005, f->film.y_ref = 0.0333, f->film.z_ref = 0.0005, f->film.lambda_p = 3.0;
    f->film.eps_r = 4.5, f->film.m_eq = 2.66e-5, f->film.E_breakdown = 3e8, f->film.relaxed_at_start = 1;
    f->elec.R_E = 1e5, f->elec.R_L = 2e11;
    f->ogden.mu1 = 315700.0, f->ogden.alpha1 = 1.7, f->ogden.mu2 = 2.903, f->ogden.alpha2 = 6.07;
    f->prony.c1 = 0.468, f->prony.nu1 = 2.08, f->prony.c2 = 0.102, f->prony.nu2 = 0.177;
    f->frame.enabled = 1, f->frame.r_c = 0.05292, f->frame.r_r = 0.06, f->frame.r_s0 = 0.1119;
    f->frame.K1 = 0.06568, f->frame.K2 = 0.0, f->frame.K3 = 0.1705, f->frame.m_s = 0.01;
    f->g = 9.81;
    p.x_start = 0.02;
    p.load.m = 0.03, p.load.k = 50.0, p.load.x0 = 0.03, p.load.c = 0.4, p.load.F0 = 1.0;
    p.stop.x_min = 0.012, p.stop.x_max = 0.038, p.stop.e = 0.5;
    return p;
}

static LoadModel built(LoadParams p)
{
    LoadModel m;
    char msg[512];
    const int ok = load_model_build(&p, &m, msg, sizeof msg) == 0;
    CHECK(ok);
    if (!ok) fprintf(stderr, "%s\n", msg);
    return m;
}

static const LoadInputs IN = {4000.0, 0.3};

/* The platform released at x_start, moving outward at 10 mm/s. */
static void moving_state(const LoadModel *m, double y[LOAD_NSTATES], LoadRef *ref)
{
    load_initial_state(m, &IN, y, ref);
    y[LS_V] = 0.01;
}

/* The stops and the start hold together, each refusal naming its range. */
static void stops_and_start_out_of_order_are_refused_with_the_range(void)
{
    const LoadParams p = defaults();
    LoadModel m = built(p);
    char msg[512];
    CHECK(fabs(m.mass - (0.01 + 2.66e-5 + 0.03)) < 1e-15);
    LoadParams b = p;
    b.stop.x_min = 0.03, b.stop.x_max = 0.02, b.x_start = 0.025;
    CHECK(load_model_build(&b, &m, msg, sizeof msg) != 0 && strstr(msg, "stop.x_min <= stop.x_max"));
    b = p, b.x_start = 0.05;
    CHECK(load_model_build(&b, &m, msg, sizeof msg) != 0 && strstr(msg, "x_start = 0.05 m is out of range"));
    b = p, b.stop.x_max = 0.2;
    CHECK(load_model_build(&b, &m, msg, sizeof msg) != 0 && strstr(msg, "stop.x_max = 0.2 m"));
}

/* Eq. (30) with the platform free: M a is the sum of its forces, and F_a is
 * the applied force less the load's inertia and weight. */
static void the_equation_of_motion_sums_its_forces(void)
{
    const LoadModel m = built(defaults());
    double y[LOAD_NSTATES];
    LoadRef ref;
    load_initial_state(&m, &IN, y, &ref);
    CHECK(ref.contact == CONTACT_NONE && y[LS_X] == 0.02 && y[LS_V] == 0.0);
    moving_state(&m, y, &ref);
    LoadEval e;
    load_evaluate(&m, &IN, &ref, y, &e);
    const double F_load = 1.0 - 50.0 * (0.02 - 0.03) - 0.4 * 0.01;
    CHECK(fabs(e.F_load - F_load) < 1e-15);
    const double net = 0.3 + F_load - e.film.F_f - e.F_static - m.mass * 9.81;
    CHECK(fabs(m.mass * e.a - net) <= 1e-12 * fabs(net));
    CHECK(fabs(e.film.F_a - (0.3 + F_load - 0.03 * (e.a + 9.81))) <= 1e-12 * fabs(e.film.F_a));
}

/* An impact on the inner stop: v+ = -e v-, the energy lost counted; a
 * bounce lower than the tolerance ends in contact; pulled away, the platform
 * is released. */
static void impacts_restitute_come_to_rest_and_release(void)
{
    const LoadModel m = built(defaults());
    double y[LOAD_NSTATES], yi[LOAD_NSTATES];
    LoadRef ref;
    moving_state(&m, y, &ref);
    memcpy(yi, y, sizeof yi);
    yi[LS_X] = 0.012 - 1e-13, yi[LS_V] = -0.2;
    LoadRef ri = ref;
    CHECK(load_event(&m, &IN, 1e-10, yi, &ri) == 1);
    CHECK(yi[LS_X] == 0.012 && yi[LS_V] == 0.1 && ri.contact == CONTACT_NONE);
    CHECK(fabs(yi[LS_EIMP] - y[LS_EIMP] - 0.5 * m.mass * (0.04 - 0.01)) < 1e-15);
    memcpy(yi, y, sizeof yi);
    yi[LS_X] = 0.012, yi[LS_V] = -1e-6;
    ri = ref;
    const LoadInputs pressing = {0.0, -20.0}; /* at 12 mm the frame pushes out by 6 N */
    CHECK(load_event(&m, &pressing, 1e-9, yi, &ri) == 1 && ri.contact == CONTACT_MIN && yi[LS_V] == 0.0);
    CHECK(fabs(yi[LS_EIMP] - y[LS_EIMP] - 0.5 * m.mass * 1e-12) < 1e-20);
    LoadEval e;
    load_evaluate(&m, &pressing, &ri, yi, &e);
    CHECK(e.a == 0.0 && e.F_stop > 0.0 && fabs(e.F_stop + e.F_free) == 0.0);
    const LoadInputs pulling = {0.0, 50.0};
    CHECK(load_event(&m, &pulling, 1e-9, yi, &ri) == 1 && ri.contact == CONTACT_NONE);
    CHECK(load_event(&m, &pulling, 1e-9, yi, &ri) == 0);
}

/* The analytic Jacobian against central differences of the rates, free
 * and in contact. */
static void the_jacobian_matches_central_differences_free_and_in_contact(void)
{
    const LoadModel m = built(defaults());
    double y[LOAD_NSTATES];
    LoadRef ref;
    moving_state(&m, y, &ref);
    for (int mode = 0; mode < 2; ++mode) {
        double yp[LOAD_NSTATES];
        memcpy(yp, y, sizeof yp);
        LoadRef rp = {IN.V_B, mode ? CONTACT_MAX : CONTACT_NONE};
        yp[LS_U] = 1e-9, yp[LS_H1] = -2e4, yp[LS_H2] = 5e3;
        double J[LOAD_NSTATES][LOAD_NSTATES], Jin[LOAD_NSTATES][LOAD_NINPUTS];
        load_rates_partials(&m, &IN, &rp, yp, J, Jin);
        double scale[LOAD_NSTATES];
        load_state_scales(&m, &IN, &rp, yp, scale);
        for (int j = 0; j < LOAD_NSTATES; ++j) {
            const double h = 1e-6 * scale[j];
            double a[LOAD_NSTATES], c[LOAD_NSTATES], ra[LOAD_NSTATES], rc[LOAD_NSTATES];
            memcpy(a, yp, sizeof a), memcpy(c, yp, sizeof c);
            a[j] += h, c[j] -= h;
            load_rates(&m, &IN, &rp, a, ra);
            load_rates(&m, &IN, &rp, c, rc);
            for (int i = 0; i < LOAD_NSTATES; ++i) {
                const double fd = (ra[i] - rc[i]) / (2 * h);
                const double tol = 1e-6 * fmax(fabs(fd), fabs(J[i][j])) + 1e-9 * fabs(ra[i] + rc[i]) / h;
                if (!(fabs(fd - J[i][j]) <= tol)) fprintf(stderr, "mode %d: J[%d][%d] = %g, fd %g\n", mode, i, j, J[i][j], fd);
                CHECK(fabs(fd - J[i][j]) <= tol);
            }
        }
    }
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(stops_and_start_out_of_order_are_refused_with_the_range),
        CASE(the_equation_of_motion_sums_its_forces),
        CASE(impacts_restitute_come_to_rest_and_release),
        CASE(the_jacobian_matches_central_differences_free_and_in_contact),
    };
    return run_cases("load_model", CASES, N_CASES(CASES), argc, argv);
}
