#include "frame.h"

#include <math.h>

void frame_reach(const FrameParams *p, double *r_s_min, double *r_s_max)
{
    /* |r_r - r_c| < r_s < r_r + r_c closes the triangle.  With a crank longer
     * than the rod, eq. (26)'s branch theta_r = -asin(r_c sin(theta_c) / r_r)
     * (xi = r_r cos(theta_r) > 0) also needs the slider beyond the crank pin's
     * foot, r_s > sqrt(r_c^2 - r_r^2): there the rod stands perpendicular to
     * the slider line, xi = 0 and eq. (29) is singular. */
    const double fold = p->r_c > p->r_r ? sqrt(p->r_c * p->r_c - p->r_r * p->r_r) : 0.0;
    *r_s_min = fmax(fabs(p->r_r - p->r_c), fold);
    *r_s_max = p->r_r + p->r_c;
}

void frame_usable_reach(const FrameParams *p, double *r_s_min, double *r_s_max)
{
    double lo, hi;
    frame_reach(p, &lo, &hi);
    const double margin = FRAME_REACH_MARGIN * (p->r_c + p->r_r);
    *r_s_min = lo + margin;
    *r_s_max = hi - margin;
}

int frame_reaches(const FrameParams *p, double r_s)
{
    double lo, hi;
    frame_usable_reach(p, &lo, &hi);
    return r_s >= lo && r_s <= hi;
}

FrameKinematics frame_kinematics(const FrameParams *p, double r_s)
{
    FrameKinematics k;
    /* eq. (26): law of cosines in the triangle pivot-crank pin-slider */
    double cc = (r_s * r_s + p->r_c * p->r_c - p->r_r * p->r_r) / (2.0 * r_s * p->r_c);
    if (cc > 1.0) cc = 1.0; /* rounding at the reach limits only */
    if (cc < -1.0) cc = -1.0;
    k.theta_c = acos(cc);
    /* theta_c in [0, pi]: its sine is the non-negative root, no sin(acos()) */
    const double sc = sqrt((1.0 - cc) * (1.0 + cc));
    k.sin_c = sc, k.cos_c = cc;
    k.theta_r = asin(-p->r_c * sc / p->r_r);
    /* eq. (29): xi = r_r cos(theta_r) > 0 */
    const double xi = sqrt(p->r_r * p->r_r - p->r_c * p->r_c * sc * sc);
    k.beta_c = 1.0 / (-p->r_c * p->r_c * sc * cc / xi - p->r_c * sc);
    k.beta_r = -p->r_c * cc * k.beta_c / xi;
    return k;
}

/* Joint angles [th_K1, th_K2, th_K3] = [th_c, th_c - th_r, th_r] (T_C of eq. 32). */
static void joint_angles(const FrameKinematics *k, double th[FRAME_JOINTS])
{
    th[0] = k->theta_c;
    th[1] = k->theta_c - k->theta_r;
    th[2] = k->theta_r;
}

FrameReference frame_reference(const FrameParams *p)
{
    FrameReference ref;
    const FrameKinematics k0 = frame_kinematics(p, p->r_s0);
    joint_angles(&k0, ref.angle0);
    return ref;
}

FrameState frame_state(const FrameParams *p, const FrameReference *ref, double r_s)
{
    FrameState st;
    st.k = frame_kinematics(p, r_s);
    double th[FRAME_JOINTS];
    joint_angles(&st.k, th);
    double u_half = 0.0;
    for (int j = 0; j < FRAME_JOINTS; ++j) {
        st.deflection[j] = th[j] - ref->angle0[j];
        u_half += 0.5 * p->K[j] * st.deflection[j] * st.deflection[j];
    }
    st.energy = 2.0 * u_half; /* two identical slider-cranks */
    /* eq. (34): e_C = T_C^t K_f (v_C - v_C0); e_Cs = 0 and e_Cm the torques on th_c, th_r */
    const double *d = st.deflection;
    const double e_cm_c = p->K[0] * d[0] + p->K[1] * d[1];
    const double e_cm_r = -p->K[1] * d[1] + p->K[2] * d[2];
    /* eq. (38), with eq. (28) e_kD = T^t e_kI: factor 2 for the two halves */
    st.spring_force = 2.0 * (st.k.beta_c * e_cm_c + st.k.beta_r * e_cm_r);
    return st;
}

void frame_joint_deflections(const FrameParams *p, double r_s, double d[FRAME_JOINTS])
{
    const FrameReference ref = frame_reference(p);
    const FrameState st = frame_state(p, &ref, r_s);
    for (int j = 0; j < FRAME_JOINTS; ++j) d[j] = st.deflection[j];
}

double frame_joint_energy(const FrameParams *p, double r_s)
{
    const FrameReference ref = frame_reference(p);
    return frame_state(p, &ref, r_s).energy;
}

double frame_spring_force(const FrameParams *p, double r_s)
{
    const FrameReference ref = frame_reference(p);
    return frame_state(p, &ref, r_s).spring_force;
}

double frame_stiffness(const FrameParams *p, const FrameState *st)
{
    const FrameKinematics *k = &st->k;
    const double sc = k->sin_c, cc = k->cos_c;
    const double xi = sqrt(p->r_r * p->r_r - p->r_c * p->r_c * sc * sc);
    const double r2 = p->r_c * p->r_c;
    /* d/dr_s of S_c, C_c and xi along the linkage (d theta_c / dr_s = beta_c) */
    const double dS = cc * k->beta_c, dC = -sc * k->beta_c;
    const double dxi = -r2 * sc * cc * k->beta_c / xi;
    /* eq. (29): beta_c = 1 / D with D = -r_c^2 S C / xi - r_c S */
    const double dD = -r2 * ((dS * cc + sc * dC) / xi - sc * cc * dxi / (xi * xi)) - p->r_c * dS;
    const double dbeta_c = -k->beta_c * k->beta_c * dD;
    /* beta_r = -r_c C beta_c / xi */
    const double dbeta_r = -p->r_c * (dC * k->beta_c / xi + cc * dbeta_c / xi - cc * k->beta_c * dxi / (xi * xi));
    const double *d = st->deflection;
    const double e_c = p->K[0] * d[0] + p->K[1] * d[1];
    const double e_r = -p->K[1] * d[1] + p->K[2] * d[2];
    /* the joints turn as [beta_c, beta_c - beta_r, beta_r] */
    const double de_c = p->K[0] * k->beta_c + p->K[1] * (k->beta_c - k->beta_r);
    const double de_r = -p->K[1] * (k->beta_c - k->beta_r) + p->K[2] * k->beta_r;
    return 2.0 * (dbeta_c * e_c + k->beta_c * de_c + dbeta_r * e_r + k->beta_r * de_r);
}

double frame_force(const FrameState *st, double moving_mass, double a, double g)
{
    return st->spring_force + moving_mass * (a + g);
}
