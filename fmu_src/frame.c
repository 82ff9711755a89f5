#include "frame.h"

#include <math.h>

void frame_reach(const FrameParams *p, double *r_s_min, double *r_s_max)
{
    *r_s_min = fabs(p->r_r - p->r_c);
    *r_s_max = p->r_r + p->r_c;
}

int frame_reaches(const FrameParams *p, double r_s)
{
    double lo, hi;
    frame_reach(p, &lo, &hi);
    return r_s > lo && r_s < hi;
}

FrameKinematics frame_kinematics(const FrameParams *p, double r_s)
{
    FrameKinematics k;
    /* eq. (26): law of cosines in the triangle pivot-crank pin-slider */
    double cc = (r_s * r_s + p->r_c * p->r_c - p->r_r * p->r_r) / (2.0 * r_s * p->r_c);
    if (cc > 1.0) cc = 1.0; /* rounding at the reach limits only */
    if (cc < -1.0) cc = -1.0;
    k.theta_c = acos(cc);
    const double sc = sin(k.theta_c);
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

void frame_joint_deflections(const FrameParams *p, double r_s, double d[FRAME_JOINTS])
{
    const FrameKinematics k = frame_kinematics(p, r_s);
    const FrameKinematics k0 = frame_kinematics(p, p->r_s0);
    double th[FRAME_JOINTS], th0[FRAME_JOINTS];
    joint_angles(&k, th);
    joint_angles(&k0, th0);
    for (int j = 0; j < FRAME_JOINTS; ++j) d[j] = th[j] - th0[j];
}

double frame_joint_energy(const FrameParams *p, double r_s)
{
    double d[FRAME_JOINTS], u_half = 0.0;
    frame_joint_deflections(p, r_s, d);
    for (int j = 0; j < FRAME_JOINTS; ++j) u_half += 0.5 * p->K[j] * d[j] * d[j];
    return 2.0 * u_half; /* two identical slider-cranks */
}

double frame_spring_force(const FrameParams *p, double r_s)
{
    const FrameKinematics k = frame_kinematics(p, r_s);
    double d[FRAME_JOINTS];
    frame_joint_deflections(p, r_s, d);
    /* eq. (34): e_C = T_C^t K_f (v_C - v_C0); e_Cs = 0 and e_Cm the torques on th_c, th_r */
    const double e_cm_c = p->K[0] * d[0] + p->K[1] * d[1];
    const double e_cm_r = -p->K[1] * d[1] + p->K[2] * d[2];
    /* eq. (38), with eq. (28) e_kD = T^t e_kI: factor 2 for the two halves */
    return 2.0 * (k.beta_c * e_cm_c + k.beta_r * e_cm_r);
}

double frame_force(const FrameParams *p, double r_s, double moving_mass, double a, double g)
{
    return frame_spring_force(p, r_s) + moving_mass * (a + g);
}
