/* Compliant frame of the seed (eqs. 24-38): two identical slider-crank
 * mechanisms (pseudo-rigid-body model) driving one slider, the platform, at
 * r_s = x.  The slider runs on the line through the crank pivot.  The three
 * joints of each half are torsion springs, undeflected at r_s = r_s0.
 * Pure functions over plain structs. */
#ifndef FRAME_H
#define FRAME_H

#define FRAME_JOINTS 3

typedef struct {
    double r_c;             /* crank length (m) */
    double r_r;             /* connecting-rod length (m) */
    double r_s0;            /* slider position of the undeflected frame (m) */
    double K[FRAME_JOINTS]; /* joint stiffness crank-ground, crank-rod, rod-slider (N.m/rad) */
} FrameParams;

typedef struct {
    double theta_c; /* crank angle, in (0, pi) */
    double theta_r; /* rod angle, -asin(r_c sin(theta_c) / r_r) */
    double sin_c, cos_c; /* of theta_c, kept for the stiffness */
    double beta_c;  /* d theta_c / d r_s, eq. (29) */
    double beta_r;  /* d theta_r / d r_s, eq. (29) */
} FrameKinematics;

/* Everything the frame contributes at one slider position, computed in one
 * pass (the FMU's outputs need all of it at every step). */
typedef struct {
    FrameKinematics k;
    double deflection[FRAME_JOINTS]; /* joint rotations from the undeflected frame */
    double energy;                   /* both halves (J) */
    double spring_force;             /* 2 T^t e_Cm of eq. (38) (N) */
} FrameState;

/* Joint angles of the undeflected frame (at r_s0), computed once. */
typedef struct {
    double angle0[FRAME_JOINTS];
} FrameReference;

FrameReference frame_reference(const FrameParams *p);
FrameState frame_state(const FrameParams *p, const FrameReference *ref, double r_s);

/* Geometric reach of the linkage: the open interval |r_r - r_c| < r_s <
 * r_r + r_c, narrowed to r_s > sqrt(r_c^2 - r_r^2) when the crank is longer
 * than the rod (eq. 26's branch, xi > 0). */
void frame_reach(const FrameParams *p, double *r_s_min, double *r_s_max);

/* Distance kept from the ends of the reach, as a fraction of r_c + r_r.
 * At a distance d from an end the linkage is nearly folded or stretched:
 * theta_c (or xi) is of order sqrt(d / L), so eq. (26)'s acos and eq. (29)'s
 * xi lose digits as L/d (a relative error of about 4 eps L / d) and beta grows
 * as sqrt(L / d), its derivative as (L / d)^1.5.  At d = 1e-6 L the
 * kinematics are still accurate to about 1e-9, beta is within 1e3 of its
 * mid-stroke size and d beta / dr_s within 1e9: finite and accurate, while a
 * linkage sized to end exactly at the stroke (a sum of links that equals the
 * stroke end up to rounding) is refused. */
#define FRAME_REACH_MARGIN 1e-6
/* The interval the model holds for: the reach with FRAME_REACH_MARGIN
 * (r_c + r_r) taken off both ends. */
void frame_usable_reach(const FrameParams *p, double *r_s_min, double *r_s_max);
/* 1 if r_s lies inside the usable reach. */
int frame_reaches(const FrameParams *p, double r_s);
/* Position and velocity analysis, eqs. (26) and (29); r_s must be in reach. */
FrameKinematics frame_kinematics(const FrameParams *p, double r_s);
/* Joint rotations from the undeflected frame, eq. (31)-(33):
 * [th_c, th_c - th_r, th_r] at r_s minus the same at r_s0. */
void frame_joint_deflections(const FrameParams *p, double r_s, double d[FRAME_JOINTS]);
/* Energy stored in the joints of both halves, 2 * 1/2 sum K_j d_j^2 (J). */
double frame_joint_energy(const FrameParams *p, double r_s);
/* Elastic frame force 2 T^t e_Cm of eq. (38): the force on the platform along
 * x from the joint springs of both halves (positive = must be pulled out). */
double frame_spring_force(const FrameParams *p, double r_s);
/* d(spring force)/d r_s at a computed state: the frame's stiffness, from the
 * derivative of eq. (29) (d beta / d r_s) and of the joint torques. */
double frame_stiffness(const FrameParams *p, const FrameState *st);
/* Whole frame force of eq. (38) at a computed state: springs plus the
 * platform inertia and gravity of eq. (30), 2 e_Is = (m_s + m_eq)(a + g). */
double frame_force(const FrameState *st, double moving_mass, double a, double g);

#endif
