/* Frame: kinematic closure, eq. (29) against finite differences, and the
 * frame force of eq. (38) against the virtual work of the joint springs. */
#include "check.h"
#include "frame.h"

static const FrameParams FR = {0.0489, 0.06, 0.0821, {0.0172, 0.0025, 0.331}};

static double theta_c_of(double r_s) { return frame_kinematics(&FR, r_s).theta_c; }
static double theta_r_of(double r_s) { return frame_kinematics(&FR, r_s).theta_r; }
static double energy_of(double r_s) { return frame_joint_energy(&FR, r_s); }

/* the slider's reach: r_r - r_c to r_r + r_c, open at both ends */
static void the_reach_is_the_links_sum_and_difference(void)
{
    double lo, hi;
    frame_reach(&FR, &lo, &hi);
    CHECK_CLOSE(lo, 0.06 - 0.0489, 1e-15, 0.0);
    CHECK_CLOSE(hi, 0.06 + 0.0489, 1e-15, 0.0);
    CHECK(frame_reaches(&FR, 0.014) && frame_reaches(&FR, 0.036));
    CHECK(!frame_reaches(&FR, 0.01) && !frame_reaches(&FR, 0.11) && !frame_reaches(&FR, lo));
}

/* the usable reach keeps FRAME_REACH_MARGIN (r_c + r_r) from both ends */
static void the_usable_reach_keeps_its_margin_and_eq29_stays_finite_there(void)
{
    double lo, hi;
    frame_reach(&FR, &lo, &hi);
    /* the usable reach keeps FRAME_REACH_MARGIN (r_c + r_r) from both ends */
    double ulo, uhi;
    frame_usable_reach(&FR, &ulo, &uhi);
    CHECK_CLOSE(ulo, lo + FRAME_REACH_MARGIN * (FR.r_c + FR.r_r), 1e-15, 0.0);
    CHECK_CLOSE(uhi, hi - FRAME_REACH_MARGIN * (FR.r_c + FR.r_r), 1e-15, 0.0);
    CHECK(frame_reaches(&FR, ulo) && frame_reaches(&FR, uhi));
    CHECK(!frame_reaches(&FR, nextafter(hi, 0.0)) && !frame_reaches(&FR, nextafter(lo, 1.0)));
    /* at the margin eq. (29) is finite and still agrees with the loop closure */
    const FrameKinematics ke = frame_kinematics(&FR, uhi);
    CHECK(isfinite(ke.beta_c) && isfinite(ke.beta_r));
    CHECK_CLOSE(ke.beta_c, CENTRAL_DIFF(theta_c_of, uhi, 1e-11), 1e-4, 0.0);
    CHECK(isfinite(frame_spring_force(&FR, uhi)) && isfinite(frame_spring_force(&FR, ulo)));
}

/* eqs. (26), (29) and (38) against the loop closure and finite differences over the reach */
static void the_loop_closes_and_eq29_and_eq38_are_the_derivatives(void)
{
    for (double r_s = 0.012; r_s < 0.108; r_s += 0.004) {
        const FrameKinematics k = frame_kinematics(&FR, r_s);
        /* eq. (26): loop closure with the slider on the line through the pivot */
        CHECK_CLOSE(FR.r_c * cos(k.theta_c) + FR.r_r * cos(k.theta_r), r_s, 1e-13, 0.0);
        CHECK_CLOSE(FR.r_c * sin(k.theta_c) + FR.r_r * sin(k.theta_r), 0.0, 0.0, 1e-15);
        CHECK(k.theta_c > 0.0 && k.theta_c < 3.14159265358979);
        /* eq. (29) */
        CHECK_CLOSE(k.beta_c, CENTRAL_DIFF(theta_c_of, r_s, 1e-8), 1e-6, 0.0);
        CHECK_CLOSE(k.beta_r, CENTRAL_DIFF(theta_r_of, r_s, 1e-8), 1e-6, 0.0);
        /* eq. (38) = 2 dU_half / dr_s (virtual work) */
        CHECK_CLOSE(frame_spring_force(&FR, r_s), CENTRAL_DIFF(energy_of, r_s, 1e-7), 1e-6, 1e-12);
    }
}

/* a crank longer than the rod: the branch ends where the rod stands perpendicular */
static void a_crank_longer_than_the_rod_ends_its_branch_at_the_fold(void)
{
    double lo, hi;
    /* a crank longer than the rod: eq. (26)'s branch ends where the rod stands
     * perpendicular to the slider line, at sqrt(r_c^2 - r_r^2) */
    const FrameParams longc = {0.05, 0.03, 0.06, {0.01, 0.01, 0.01}};
    frame_reach(&longc, &lo, &hi);
    CHECK_CLOSE(lo, 0.04, 1e-15, 0.0);
    CHECK_CLOSE(hi, 0.08, 1e-15, 0.0);
    CHECK(!frame_reaches(&longc, 0.03) && frame_reaches(&longc, 0.041));
    CHECK(!frame_reaches(&longc, nextafter(0.04, 1.0))); /* one ulp past the fold: inside the margin */
    const FrameKinematics kl = frame_kinematics(&longc, 0.05);
    CHECK(cos(kl.theta_r) > 0.0);
    CHECK_CLOSE(longc.r_c * cos(kl.theta_c) + longc.r_r * cos(kl.theta_r), 0.05, 1e-13, 0.0);
}

/* no energy and no force undeflected, an outward push below r_s0, and (m_s + m_eq)(a + g) */
static void the_undeflected_frame_carries_nothing_and_eq30_adds_inertia(void)
{
    /* undeflected frame: no energy and no force */
    CHECK_CLOSE(frame_joint_energy(&FR, FR.r_s0), 0.0, 0.0, 1e-18);
    CHECK_CLOSE(frame_spring_force(&FR, FR.r_s0), 0.0, 0.0, 1e-15);
    /* a frame precompressed below r_s0 pushes outward: F_s < 0 */
    CHECK(frame_spring_force(&FR, 0.03) < 0.0);
    /* inertia and gravity of eq. (30): (m_s + m_eq)(a + g) */
    const FrameReference ref = frame_reference(&FR);
    const FrameState st = frame_state(&FR, &ref, 0.03);
    CHECK_CLOSE(frame_force(&st, 0.01, 2.0, 9.81) - frame_spring_force(&FR, 0.03), 0.01 * 11.81,
                1e-12, 0.0);
}

/* joint rotations [th_c, th_c - th_r, th_r] by hand at one point */
static void the_joint_rotations_by_hand(void)
{
    /* joint rotations [th_c, th_c - th_r, th_r] by hand at one point */
    double d[FRAME_JOINTS];
    frame_joint_deflections(&FR, 0.03, d);
    const FrameKinematics k = frame_kinematics(&FR, 0.03), k0 = frame_kinematics(&FR, FR.r_s0);
    CHECK_CLOSE(d[0], k.theta_c - k0.theta_c, 1e-15, 0.0);
    CHECK_CLOSE(d[1], (k.theta_c - k.theta_r) - (k0.theta_c - k0.theta_r), 1e-15, 0.0);
    CHECK_CLOSE(d[2], k.theta_r - k0.theta_r, 1e-15, 0.0);
}

int main(int argc, char **argv)
{
    static const TestCase CASES[] = {
        CASE(the_reach_is_the_links_sum_and_difference),
        CASE(the_usable_reach_keeps_its_margin_and_eq29_stays_finite_there),
        CASE(the_loop_closes_and_eq29_and_eq38_are_the_derivatives),
        CASE(a_crank_longer_than_the_rod_ends_its_branch_at_the_fold),
        CASE(the_undeflected_frame_carries_nothing_and_eq30_adds_inertia),
        CASE(the_joint_rotations_by_hand),
    };
    return run_cases("frame", CASES, N_CASES(CASES), argc, argv);
}
