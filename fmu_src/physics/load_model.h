/* The actuator driving a load: the platform of the seed's test rig set
 * free.  Its position x and velocity v become states, integrated from the
 * equation of motion of eq. (30) with the platform free,
 *
 *   M a = F_ext + F_load(x, v) + F_stop - F_f - F_s,static - M g,
 *   M = (m_s if the frame is on) + m_eq + load.m,
 *   F_load = load.F0 - load.k (x - load.x0) - load.c v,
 *
 * with F_f the film force (eq. 5) and F_s,static the frame's spring force
 * 2 T^t e_Cm (eq. 38 without its inertia term).  The film and the frame
 * are dea_model.c's, evaluated at the platform's state: nothing of the
 * physics is written twice.
 *
 * End stops at stop.x_min <= x <= stop.x_max.  Contact model: rigid stops,
 * an impact reverses the velocity with the coefficient of restitution
 * stop.e (v+ = -e v-, the kinetic energy lost counted in E_impact); when
 * the bounce that follows would rise less than the position tolerance
 * above the stop (v+^2 / (2 a_toward) < tol), or e = 0, the platform comes
 * to rest in contact: x held at the stop, v = a = 0, and the stop supplies
 * the force that holds it, F_stop (>= 0 at x_min, <= 0 at x_max).  Contact
 * ends when F_stop would change sign (the net force pulls the platform
 * away).  Impacts and releases are events located by root functions.
 * Stops that coincide clamp the platform (a blocked actuator). */
#ifndef LOAD_MODEL_H
#define LOAD_MODEL_H

#include <stddef.h>

#include "dea_model.h"

typedef struct {
    DeaParams film; /* the film, its electrical circuit and the frame, as in the first FMU */
    double x_start;
    struct {
        double m, k, x0, c, F0;
    } load;
    struct {
        double x_min, x_max, e;
    } stop;
} LoadParams;

typedef struct {
    double V_B, F_ext;
} LoadInputs;

typedef struct {
    DeaOutputs film; /* every output of the position-driven FMU, at the platform's state */
    double x, v, a, F_stop, F_load;
    double E_kin, U_load, W_ext, E_damp, W_ve, E_impact;
} LoadOutputs;

enum {
    LS_U,     /* charge deficit q - k C(x) V_ref (C), eq. (4) */
    LS_H1,    /* Prony history stresses (Pa), eqs. (19)-(22) */
    LS_H2,
    LS_X,     /* platform position (m) */
    LS_V,     /* platform velocity (m/s) */
    LS_EB,    /* energy from the source (J) */
    LS_ERE,   /* lost in the electrodes (J) */
    LS_ERL,   /* lost by leakage (J) */
    LS_WEM,   /* electrical energy turned into mechanical work, -int F_em v dt (J) */
    LS_WEXT,  /* work of F_ext, int F_ext v dt (J) */
    LS_EDAMP, /* dissipated in the load's damper, int c v^2 dt (J) */
    LS_WVE,   /* work done on the viscoelastic film, int F_ve v dt (J) */
    LS_EIMP,  /* kinetic energy lost in impacts on the stops (J); changes only at events */
    LS_H3,    /* Prony history stresses of branches 3 and 4 (Pa): 0 unless the film has them */
    LS_H4,
    LOAD_NSTATES
};
/* With the seed's two Prony terms: u, h1, h2, x, v are CVODE's and the
 * LOAD_NQUAD energies after them quadratures (h3, h4 unused, at no cost);
 * with three or four terms CVODE solves every state (load_solved_states). */
#define LOAD_NSOLVED 5
#define LOAD_NQUAD 8

/* Where the platform is: free, resting against a stop, or clamped. */
enum { CONTACT_NONE, CONTACT_MIN, CONTACT_MAX, CONTACT_CLAMPED };

/* What the state refers to: the voltage the charge deficit is measured
 * from (as in the first FMU; the position is the state's own x) and the
 * contact, the model's discrete state. */
typedef struct {
    double V_ref;
    int contact;
} LoadRef;

typedef struct {
    DeaModel film;
    double x_start;
    double mass; /* M */
    double load_m, k, x0, c, F0;
    double x_min, x_max, e;
} LoadModel;

/* Indices of the inputs, for the partial derivatives. */
enum { LIN_V_B, LIN_F_EXT, LOAD_NINPUTS };

/* The model from parameters each in its range (the table checks those):
 * the film and frame as dea_model_build does, the stops ordered and inside
 * the film's and the frame's domain, x_start between them, e in [0, 1].
 * Returns 0, or -1 with a message naming the values and the allowed range. */
/* The first n_solved states are CVODE's in Co-Simulation, the n_quad after them quadratures. */
void load_solved_states(const LoadModel *m, int *n_solved, int *n_quad);
int load_model_build(const LoadParams *p, LoadModel *m, char *msg, size_t msg_len);

/* The initial state: at rest at x_start, the film as in the first FMU; in
 * contact if x_start is at a stop the net force presses it against. */
void load_initial_state(const LoadModel *m, const LoadInputs *in, double y[LOAD_NSTATES], LoadRef *ref);

/* Everything at one instant. */
typedef struct {
    DeaPoint point;      /* the film's point: x, v, a, V_B, V_ref */
    double sigma_e;      /* the film's elastic stress (eq. 13) */
    DeaOutputs film;     /* the film's and the frame's outputs there */
    double F_static;     /* frame spring force (0 without the frame) */
    double F_load;       /* load.F0 - load.k (x - x0) - load.c v */
    double F_free;       /* net outward force without the stop: F_ext + F_load - F_f - F_static - M g */
    double a, F_stop;
} LoadEval;

void load_evaluate(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                   LoadEval *e);
/* Rates of every state (also those of the quadratures, from the same point). */
void load_rates(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                double ydot[LOAD_NSTATES]);
/* J[i][j] = d ydot_i / d y_j and Jin[i][k] = d ydot_i / d input_k, analytic. */
void load_rates_partials(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                         double J[LOAD_NSTATES][LOAD_NSTATES], double Jin[LOAD_NSTATES][LOAD_NINPUTS]);
void load_outputs(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                  LoadOutputs *out);
/* d(each output)/d input_k and / d state_j, in the layout of LoadOutputs. */
typedef struct {
    LoadOutputs by_input[LOAD_NINPUTS];
    LoadOutputs by_state[LOAD_NSTATES];
} LoadOutputPartials;
void load_outputs_partials(const LoadModel *m, const LoadInputs *in, const LoadRef *ref,
                           const double y[LOAD_NSTATES], LoadOutputPartials *d);

/* Root functions: [0], [1] the events of the stops, dimensionless (free:
 * (x - x_min) / stroke and (x_max - x) / stroke; in contact: the stop's
 * force over 1 N, which changes sign at the release), then the early-return
 * roots of the first FMU (F_f, and |E| - E_breakdown). */
#define LOAD_NEVENT_ROOTS 2
#define LOAD_NROOTS 4
void load_roots(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                double g[LOAD_NROOTS]);
/* At an event (a root, or an event of Model Exchange): an impact, the
 * coming to rest or a release, as the state requires; x_tol is the
 * position tolerance (a bounce lower than it ends in contact).  Returns 1
 * if y or the contact changed. */
int load_event(const LoadModel *m, const LoadInputs *in, double x_tol, double y[LOAD_NSTATES], LoadRef *ref);

/* Natural magnitudes of the states, for absolute tolerances and nominals. */
/* Nominal magnitudes of the physical states from the parameters alone (the
 * film's as dea_state_nominals; the position the stops' magnitude, the
 * velocity that length per second, the load's energies the film's at
 * breakdown). */
void load_state_nominals(const LoadModel *m, double nominal[LOAD_NSTATES]);
/* What Model Exchange measures the states from after an event: the film's
 * as dea_state_offsets, the platform's and the load's energies from 0. */
void load_state_offsets(const LoadModel *m, const double y[LOAD_NSTATES], double offset[LOAD_NSTATES],
                        double limit[LOAD_NSTATES]);
void load_state_scales(const LoadModel *m, const LoadInputs *in, const LoadRef *ref, const double y[LOAD_NSTATES],
                       double scale[LOAD_NSTATES]);

#endif
