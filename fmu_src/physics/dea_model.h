/* Assembly of the seed's subsystems into one ODE (eq. 4 and eqs. 19-22) and
 * the algebraic forces around it (eqs. 5, 7, 23, 38), with the analytic
 * partial derivatives of both.
 *
 * The platform position x(t) is imposed from outside, so the frame and the
 * platform inertia are algebraic: they add to the thrust but carry no state.
 * The states are the electrode charge (as its deficit from the quasi-static
 * charge, see film_electrical.h), the two Prony history stresses and
 * four energy integrals that make the energy balance exact to the solver's
 * tolerance.  Pure functions over plain structs; nothing here knows of an
 * FMU (the variable table and the instance are the binding's). */
#ifndef DEA_MODEL_H
#define DEA_MODEL_H

#include <stddef.h>

#include "film_electrical.h"
#include "film_qlv.h"
#include "frame.h"
#include "text.h"

/* Parameters, named as in the FMU contract (film.x_ref is film.x_ref). */
typedef struct {
    struct {
        double x_ref, y_ref, z_ref, lambda_p, eps_r, m_eq, E_breakdown;
        int relaxed_at_start;
        int deformation; /* a Deformation: 0 pure shear (the seed's), 1 uniaxial, 2 equibiaxial */
        int slack;       /* a membrane that carries no compression */
    } film;
    struct {
        double R_E, R_L;
    } elec;
    struct {
        double mu1, alpha1, mu2, alpha2, mu3, alpha3; /* mu3 = 0: the seed's two terms */
    } ogden;
    struct {
        double c1, nu1, c2, nu2, c3, nu3, c4, nu4; /* c3 = c4 = 0: the seed's two terms */
    } prony;
    struct {
        int enabled;
        double r_c, r_r, r_s0, K1, K2, K3, m_s;
    } frame;
    double g;
} DeaParams;

/* Inputs of the contract: the source voltage and the imposed trajectory. */
typedef struct {
    double V_B, x, v, a;
} DeaInputs;

/* Every output of the FMU. */
typedef struct {
    double F_a, F_f, F_ve, F_em, F_s;
    double q, V_DE, i_B, C_DE, lambda, E_field;
    double z, sigma_ve, P_B, W_es, E_B, E_RE, E_RL, W_em, U_s, theta_c, theta_r;
} DeaOutputs;

enum {
    ST_U,   /* charge deficit u = q - k C_DE V_B relative to DeaChargeRef (C), eq. (4) */
    ST_H1,  /* Prony history stress of branch 1 (Pa) */
    ST_H2,  /* Prony history stress of branch 2 (Pa) */
    ST_EB,  /* energy delivered by the source, int V_B i_B dt (J) */
    ST_ERE, /* energy lost in the electrodes, int R_E i_B^2 dt (J) */
    ST_ERL, /* energy lost by leakage, int V_DE^2 / R_L dt (J) */
    ST_WEM, /* electrical energy turned into mechanical work, -int F_em v dt (J) */
    ST_H3,  /* Prony history stresses of branches 3 and 4 (Pa), for a film that */
    ST_H4,  /* needs them (prony.c3, prony.c4 > 0); 0 otherwise */
    DEA_NSTATES
};
/* With the seed's two Prony terms the first DEA_NODE states are CVODE's and
 * the DEA_NQUAD energy integrals after them are quadratures (their rates do
 * not feed back) integrated by the driver; the last two states are unused
 * and cost nothing.  With three or four terms CVODE solves every state
 * (dea_solved_states). */
#define DEA_NODE 3
#define DEA_NQUAD 4
/* The Prony branches a film may have, and the states that carry them. */
#define DEA_PRONY_TERMS PRONY_MAX_TERMS
extern const int DEA_HISTORY_STATE[DEA_PRONY_TERMS];

/* The coefficients of the voltage limit (dea_voltage_limit), from the
 * parameters: logarithms at x = 1 m and the closed form's factors. */
typedef struct {
    double ln_maxwell, ln_power, ln_energy;
    /* the limit at the largest position the model holds: every |V_B| up to
     * it is within the limit wherever the film is (the limit falls with x) */
    double everywhere;
    double A, B, C;
    int closed_form;
} VoltageLimit;

/* The subsystems' structs built from DeaParams, plus derived constants. */
typedef struct {
    FilmGeometry geom;
    FilmCircuit circ;
    OgdenParams ogden;
    OgdenPrestretched ogden_film; /* the law at the film's prestretch */
    PronyParams prony;
    FrameParams frame;
    FrameReference frame_ref; /* undeflected joint angles, from frame */
    int frame_enabled;
    int relaxed_at_start;
    int all_solved; /* three or four Prony terms: CVODE solves every state */
    int slack;      /* F_f = max(0, F_ve + F_em) */
    double cap_k;   /* C ~ x^k (film_capacitance_exponent) */
    double thinning; /* z ~ lambda^-b (deformation_thinning) */
    double moving_mass; /* m_s + m_eq, eq. (30) */
    double g;
    double E_breakdown;
    /* positions the model holds for: the frame's usable reach (when the frame
     * is on) and the film's finite range (see dea_film_range) */
    double x_min, x_max;
    double film_x_min, film_x_max;
    VoltageLimit volt;
} DeaModel;

/* The largest magnitude a physical quantity of the model may take.  DBL_MAX
 * is about 2^1024; 2^1000 keeps 2^24 of headroom for the sums and products
 * each output is formed from (sigma_ve adds up to twelve stress terms, the
 * stiffness multiplies a stress by alpha / lambda, the force by a
 * cross-section), so that a quantity within the limit never makes an output
 * overflow.  The reciprocal bounds the quantities the model divides by. */
#define DEA_MAGNITUDE_LIMIT 0x1p1000

/* The configuration the charge deficit refers to: q = u + k C(x) V_B.
 * During a step it is the trajectory itself; between steps it is where the
 * last step ended. */
typedef struct {
    double x, V_B;
} DeaChargeRef;

/* The position imposed over one or more communication steps, from its
 * anchor t0 (the start of the step that began it): x(t) = x0 + v0 tau +
 * a0 tau^2 / 2 with tau = t - t0; V_B held.  Steps whose inputs continue it
 * keep the anchor, so that the position is computed from the same polynomial
 * throughout and no rounding accumulates from step to step. */
typedef struct {
    double t0, x0, v0, a0, V_B;
} DeaTrajectory;

double dea_trajectory_position(const DeaTrajectory *tr, double t);
double dea_trajectory_velocity(const DeaTrajectory *tr, double t);
/* Smallest and largest position over [t_from, t_to]. */
void dea_trajectory_range(const DeaTrajectory *tr, double t_from, double t_to, double *x_min, double *x_max);

/* The film's law from the parameters, as the model uses it: the third
 * Ogden term only where it is given (mu3 != 0), the third and fourth Prony
 * branches only where they are (c3, c4 != 0), so that the seed's film pays
 * nothing for them. */
static inline OgdenParams dea_ogden_law(const DeaParams *p)
{
    return (OgdenParams){p->ogden.mu3 != 0.0 ? 3 : 2, {p->ogden.mu1, p->ogden.mu2, p->ogden.mu3},
                         {p->ogden.alpha1, p->ogden.alpha2, p->ogden.alpha3}};
}
static inline PronyParams dea_prony_law(const DeaParams *p)
{
    return (PronyParams){p->prony.c4 != 0.0 ? 4 : p->prony.c3 != 0.0 ? 3 : 2,
                         {p->prony.c1, p->prony.c2, p->prony.c3, p->prony.c4},
                         {p->prony.nu1, p->prony.nu2, p->prony.nu3, p->prony.nu4}};
}

/* Builds the model from parameters that each lie in their physical range
 * (the binding's table checks those one by one), checking what only holds
 * together: c1 + c2 <= 1, a stable Ogden response, the Maxwell stress at
 * breakdown, the frame's reach of r_s0 and the film's finite range over it.
 * Returns 0, or -1 with a message naming the parameters, their values and
 * the allowed range in msg. */
int dea_model_build(const DeaParams *p, DeaModel *m, char *msg, size_t msg_len);
/* How Co-Simulation's solver sees the states: the first n_solved are
 * CVODE's, the n_quad after them quadratures (DEA_NODE and DEA_NQUAD with
 * the seed's two Prony terms, all states and none with more). */
void dea_solved_states(const DeaModel *m, int *n_solved, int *n_quad);
/* Initial state at the inputs (contract: electrical steady state, film
 * relaxed or freshly stretched, energy integrals zero). */
void dea_initial_state(const DeaModel *m, const DeaInputs *in, double y[DEA_NSTATES]);
/* All outputs at position x, acceleration a and voltage V_B, with the
 * charge deficit in y referring to ref. */
void dea_outputs(const DeaModel *m, double x, double a, double V_B, const double y[DEA_NSTATES],
                 const DeaChargeRef *ref, DeaOutputs *out);
/* Charge on the electrodes from the state. */
double dea_charge(const DeaModel *m, const double y[DEA_NSTATES], const DeaChargeRef *ref);
/* Re-expresses the charge deficit relative to a new configuration, keeping
 * the charge (a jump of x or V_B does not move charge instantly). */
void dea_rebase_charge(const DeaModel *m, double y[DEA_NSTATES], const DeaChargeRef *from,
                       const DeaChargeRef *to);
/* The point the model is evaluated at: position, velocity and acceleration
 * of the platform, the source voltage, and V_ref, the voltage the charge
 * deficit refers to (q = u + k C(x) V_ref).  On a Co-Simulation step V_ref
 * is the step's V_B; in Model Exchange it is V_B at the last event, and a
 * V_B that differs from it drives the deficit through (V_B - V_ref) / R_E. */
typedef struct {
    double x, v, a, V_B, V_ref;
} DeaPoint;

/* Indices of the inputs, for the partial derivatives. */
enum { IN_V_B, IN_X, IN_V, IN_A, DEA_NINPUTS };

/* The point on a trajectory at time t (V_ref = V_B). */
DeaPoint dea_point_on(const DeaTrajectory *tr, double t);
/* The model's rates, in one formulation at a point, u relative to (x, V_ref)
 * (eqs. 4, 21-22 and the energy integrals): Co-Simulation evaluates them at
 * the point of its trajectory (dea_point_on), Model Exchange and the load
 * model at their own.  dea_rates gives all DEA_NSTATES (what CVODE solves for
 * a film of three or four Prony terms); dea_solved_rates the DEA_NODE that
 * CVODE solves for the seed's two-term film, dea_energy_rates the DEA_NQUAD
 * energy rates from them (its quadratures). */
void dea_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], double ydot[DEA_NSTATES]);
void dea_solved_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NODE], double ydot[DEA_NODE]);
void dea_energy_rates(const DeaModel *m, const DeaPoint *p, const double y[DEA_NODE], double rates[DEA_NQUAD]);
/* d ydot / d y alone (what CVODE's Newton iteration needs), J[i][j] =
 * d ydot_i / d y_j: the by-state half of dea_rates_partials. */
void dea_state_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES],
                        double J[DEA_NSTATES][DEA_NSTATES]);
/* The elastic stress sigma_e(x) of the film's stretch at position x (eq. 13),
 * and the rates and outputs at a point with it given: a model that needs
 * both at one point (load_model.c) computes the Ogden law once. */
double dea_elastic_stress(const DeaModel *m, double x);
void dea_rates_at_stress(const DeaModel *m, const DeaPoint *p, double sigma_e, const double y[DEA_NSTATES],
                         double ydot[DEA_NSTATES]);
void dea_outputs_at_stress(const DeaModel *m, const DeaPoint *p, double sigma_e, const double y[DEA_NSTATES],
                           DeaOutputs *out);
/* Partial derivatives of those rates: J[i][j] = d ydot_i / d y_j and
 * Jin[i][k] = d ydot_i / d input_k (IN_V_B ... IN_A). */
void dea_rates_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES],
                        double J[DEA_NSTATES][DEA_NSTATES], double Jin[DEA_NSTATES][DEA_NINPUTS]);
/* All outputs at a point, u relative to (x, V_ref). */
void dea_outputs_at(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], DeaOutputs *out);
/* Partial derivatives of every output at a point: by_input[k] holds
 * d(each output)/d input_k in the layout of DeaOutputs, by_state[j] the
 * same for state j (u relative to (x, V_ref), so that d q / d x = k C' V_ref). */
typedef struct {
    DeaOutputs by_input[DEA_NINPUTS];
    DeaOutputs by_state[DEA_NSTATES];
} DeaOutputPartials;
void dea_outputs_partials(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], DeaOutputPartials *d);
/* The charge deficit's fast mode on a Co-Simulation trajectory (eq. 4):
 * du/dt = -lambda(t) u + f(t), with lambda = (1/R_E + 1/R_L) / C_DE(x(t))
 * the circuit's decay rate and f = -k V_B dC/dt the drive of the motion,
 * is linear in u, and nothing else the solver integrates depends on u.
 * Its slow solution, to second order in 1/lambda over the motion's time
 * scale, is u_s = f / lambda - (f / lambda)' / lambda.
 * dea_deficit_fast_mode gives u - u_s at t (the transient the solver may
 * split off, its amplitude) and returns 1 where the split holds to the
 * solver's standard: a film whose energies are quadratures (two Prony
 * terms) and a capacitance that moves by less than 1 % over 60 time
 * constants of the circuit, so that lambda is smooth on the transient's
 * scale.  Else 0. */
double dea_deficit_decay_rate(const DeaModel *m, double x);
int dea_deficit_fast_mode(const DeaModel *m, const DeaTrajectory *tr, double t, double u, double *amplitude);
/* Root functions of a point: the film force F_f (losing tension at 0) and
 * |E| - film.E_breakdown (the breakdown field), for an early return. */
void dea_roots(const DeaModel *m, const DeaPoint *p, const double y[DEA_NSTATES], double g[2]);

/* The warnings of the contract, once per crossing: the field above
 * film.E_breakdown, the film force F_f <= 0 (lost tension).  flags holds
 * what was crossed; warn(ctx, text) is called for each new crossing at t.
 * Returns the number issued. */
int dea_warnings(const DeaModel *m, const DeaOutputs *o, unsigned *flags, double t,
                 void (*warn)(void *ctx, const char *text), void *ctx);

/* Nominal magnitudes of the states from the parameters alone, for Model
 * Exchange: the charge that puts the breakdown field across the film at its
 * reference length, eps E_bd x' y_p (eq. 2 with V = E_bd z); 3 % of the
 * moduli |mu1| + |mu2| (eq. 13's scale) for the histories, which Model
 * Exchange measures from the last event (dea_state_offsets); the
 * electrostatic energy at the breakdown field in the film's volume, eps
 * E_bd^2 x' y' z' / 2 (constant: eq. 1, incompressible), for the energy
 * integrals, and a tenth of it for the mechanical work. */
void dea_state_nominals(const DeaModel *m, double nominal[DEA_NSTATES]);

/* What Model Exchange measures the physical state y from after an event,
 * and how far y may move from it before a step event (model_me_offsets):
 * the histories from their own values, up to a modulus scale (|mu1| +
 * |mu2|); every other state from 0, for ever (INFINITY). */
void dea_state_offsets(const DeaModel *m, const double y[DEA_NSTATES], double offset[DEA_NSTATES],
                       double limit[DEA_NSTATES]);

/* A natural magnitude of each state at the inputs, for absolute tolerances. */
void dea_state_scales(const DeaModel *m, const DeaInputs *in, const double y[DEA_NSTATES],
                      double scale[DEA_NSTATES]);

#endif
