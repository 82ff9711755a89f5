/* What a model provides to the instance core (instance.c): one FMU binary
 * is the core, its FMI shims and one binding.  The binding's header
 * (MODEL_BINDING, chosen by the build) defines the types ModelParams,
 * ModelInputs, ModelOutputs, Model, ModelReference and ModelOutputPartials,
 * the sizes MODEL_NSTATES (continuous states), MODEL_NSOLVED (of which
 * CVODE solves the first ones in Co-Simulation; the rest are quadratures),
 * MODEL_NINPUTS, MODEL_NROOTS (root functions, of which the first
 * MODEL_NEVENT_ROOTS are the model's own events, watched always, and the
 * rest are where FMI 3 Co-Simulation may return early), MODEL_NEVENT_INDICATORS
 * (Model Exchange's event indicators: 0, or the event roots), the variable
 * table MODEL_VARIABLES(X) and the units MODEL_UNITS(U).
 *
 * The inputs set at an instant t0 define a trajectory: the binding says how
 * they evolve from there (a position imposed as x + v tau + a tau^2 / 2, or
 * inputs simply held), whether new inputs continue a trajectory, and where
 * the model's domain ends.  The solver state refers to a ModelReference
 * (for the actuator, the configuration the charge deficit is measured from;
 * for the actuator driving a load, also its contact with the stops, the
 * model's discrete state), which the binding re-expresses when the inputs
 * jump and updates at the model's events. */
#ifndef MODEL_API_H
#define MODEL_API_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#ifdef MODEL_BINDING
#include MODEL_BINDING
#else /* a source FMU's build: its generated model_binding.h names the binding */
#include "model_binding.h"
#endif
#include "solver.h"
#include "solver_variables.h"

/* The quadratures after the MODEL_NSOLVED solved states, in the common
 * case: the rest of the states unless the binding says otherwise (a state
 * that is neither, unused, comes after them). */
#ifndef MODEL_NQUAD
#define MODEL_NQUAD (MODEL_NSTATES - MODEL_NSOLVED)
#endif

/* Inputs that differ only by rounding continue a step (the contract): two
 * values are the same up to rounding within MODEL_CONTINUATION_ULPS units in
 * the last place of the magnitude they are computed from (a master that
 * interpolates a constant between table rows, or evaluates its profile with
 * another formula, lands a few ulps away).  Every binding's
 * model_inputs_continue uses this rule. */
#define MODEL_CONTINUATION_ULPS 16.0
static inline double model_rounding(double magnitude) { return MODEL_CONTINUATION_ULPS * DBL_EPSILON * magnitude; }
/* The larger of two numbers that are not NaN: fmax without its NaN rule,
 * which compilers keep as a call to libm (a step's tests of its inputs
 * take several). */
static inline double model_larger(double a, double b) { return a > b ? a : b; }
static inline int model_same_up_to_rounding(double a, double b)
{
    /* an infinite value is within any multiple of its own rounding of
     * anything: only finite values can be the same up to rounding */
    if (!(isfinite(a) && isfinite(b))) return a == b;
    return fabs(a - b) <= model_rounding(model_larger(fabs(a), fabs(b)));
}

/* The inputs as set at the instant t0 (on the FMU's clock). */
typedef struct {
    double t0;
    ModelInputs in;
} ModelTrajectory;

/* Solver settings of the instance, set like parameters (group SOLVER): the
 * driver's limits themselves, each with its row in SOLVER_PARAMETER_ROWS. */
typedef SolverLimits SolverParams;
#define SOLVER_ROW_BYTES(vr, name, type, ...) +sizeof(VAR_CTYPE_##type)
_Static_assert(sizeof(SolverParams) == 0 SOLVER_PARAMETER_ROWS(SOLVER_ROW_BYTES),
               "every field of SolverLimits needs its row in SOLVER_PARAMETER_ROWS (solver_variables.h)");

/* Solver counters, read like outputs (group COUNTER). */
typedef struct {
    int steps, rhs_evals, jac_evals, restarts;
} SolverCounters;

/* The model from its parameters (each already in its range): 0, or -1
 * with a message naming what does not hold together. */
int model_build(const ModelParams *p, Model *m, char *msg, size_t len);
/* The inputs at t on a trajectory (held ones unchanged). */
ModelInputs model_inputs_at(const ModelTrajectory *tr, double t);
/* Whether inputs given at t continue the trajectory up to rounding (tick:
 * the resolution of the FMU's clock there). */
int model_inputs_continue(const ModelTrajectory *tr, double t, const ModelInputs *given, double tick);
/* Whether setting this input starts a new trajectory (the position, its
 * velocity and acceleration) or takes effect on the current one (a held
 * input, the voltage). */
int model_input_starts_trajectory(unsigned vr);
/* The inputs at a point of a trajectory with the held ones and the
 * velocity as they are set now (what the outputs and checks see). */
void model_inputs_as_set(ModelInputs *at, const ModelInputs *set);
/* The inputs usable at an instant: 0, or -1 with a message. */
int model_check_inputs(const Model *m, const ModelInputs *in, char *msg, size_t len);
/* The trajectory inside the domain over [t_from, t_to]: 0, or -1. */
int model_check_interval(const Model *m, const ModelTrajectory *tr, double t_from, double t_to, char *msg, size_t len);
/* The initial state at the inputs, and what it refers to. */
void model_initial_state(const Model *m, const ModelInputs *in, double y[MODEL_NSTATES], ModelReference *ref);
/* What a state at these inputs refers to (keeping of the current reference
 * what the inputs do not define); and the state re-expressed from one
 * reference to another (the physical state kept). */
ModelReference model_reference_at(const ModelReference *current, const ModelInputs *in);
/* The reference of a Model Exchange state, which follows the trajectory
 * between events: updated to the inputs now, keeping what only an event
 * changes (the actuator: x follows, V_ref stays). */
void model_reference_follow(ModelReference *ref, const ModelInputs *now);
/* The reference under which the state vector holds the physical state
 * itself (for the actuators, the charge q = u + k C(x) V_ref with V_ref = 0,
 * and the contact kept): Model Exchange's continuous states, which depend
 * on no input, so that the environment's solver sees states that move
 * continuously whatever the inputs do and an input never needs an event. */
ModelReference model_physical_reference(const ModelReference *current);
/* Nominal magnitudes of the physical states, from the parameters alone
 * (declared in the model descriptions from the defaults and returned by
 * GetNominalsOfContinuousStates: they never change within a run). */
void model_nominals(const Model *m, double nominal[MODEL_NSTATES]);
void model_rebase(const Model *m, double y[MODEL_NSTATES], const ModelReference *from, const ModelReference *to);
/* How many of the states CVODE solves in Co-Simulation (the first
 * n_solved) and how many after them are quadratures: MODEL_NSOLVED and
 * MODEL_NSTATES - MODEL_NSOLVED, unless the parameters ask for more solved
 * states (a film with more Prony branches); fixed once the model is built. */
void model_solver_split(const Model *m, int *n_solved, int *n_quad);
/* The solver's state (its first n_solved entries) as a whole state, the
 * quadratures at 0 (no rate depends on them); copies of constant size in
 * the common case (inlined). */
static inline int model_whole_state(const Model *m, const double *y, double whole[MODEL_NSTATES],
                                            int *n_quad)
{
    int n_solved;
    model_solver_split(m, &n_solved, n_quad);
    memset(whole, 0, sizeof(double) * MODEL_NSTATES);
    if (n_solved == MODEL_NSOLVED) memcpy(whole, y, sizeof(double) * MODEL_NSOLVED);
    else memcpy(whole, y, sizeof(double) * (size_t)n_solved);
    return n_solved;
}

/* Co-Simulation along a trajectory, the state referring to ref: the rates
 * of the solved states, their Jacobian (row-major), the quadratures' rates;
 * and, in any interface, the root functions (of the solved states, which
 * come first in y). */
void model_rhs_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double *ydot);
void model_jacobian_solved(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                           const double *y, double *J);
void model_quadrature_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, double *rates);
void model_roots(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *g);
/* Co-Simulation, at a restart at t on a trajectory from the state y: a
 * fast linear mode of a solved state for the solver to split off
 * (SolverFastMode, solver.h), with the slow part started on its slow
 * solution; 1 if the model has one there, else 0.  model_fast_rate is its
 * decay rate at t. */
int model_fast_mode(const Model *m, const ModelTrajectory *tr, double t, const double *y, SolverFastMode *mode);
double model_fast_rate(const Model *m, const ModelTrajectory *tr, double t);
/* Model Exchange: what the environment's states are measured from after an
 * event at t, the physical state there being y (referring to ref): the
 * environment's state is y - offset, fixed until the next event; and how
 * far the physical state may move from it before a completed step asks for
 * an event to take it again (limit, INFINITY for never).  A master weighs a
 * state's local error by rtol |state| + its absolute tolerance, so a state
 * that is large beside the part that moves (a relaxation history, of the
 * size of the stress, at rest) is integrated at a tolerance far looser than
 * its output needs; measured from where it was, the state is as small as
 * what moves.  The default: 0, the physical state. */
void model_me_offsets(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                      double offset[MODEL_NSTATES], double limit[MODEL_NSTATES]);
/* The model's event at t (an event root crossed, or an event of Model
 * Exchange): the state and its reference updated as the model requires
 * (an impact, a contact that begins or ends); rtol is the relative
 * tolerance of the run.  Returns 1 if anything changed. */
int model_event(const Model *m, const ModelTrajectory *tr, double t, double rtol, double *y, ModelReference *ref);
/* What a state refers to lies in the domain (a restored state): 0, or -1. */
int model_check_reference(const Model *m, const ModelReference *ref, char *msg, size_t len);
/* Any interface, at the instant t of a trajectory, the state y referring
 * to ref (in Model Exchange: the states the environment set):  the rates of
 * all states, their partials (J: d ydot / d y, Jin: d ydot / d input, the
 * inputs as in the table), the outputs (every field of out; V_B, if
 * now_inputs is not NULL, as set there), and the outputs' partials. */
void model_rates(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref, const double *y,
                 double *ydot);
void model_rates_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                          const double *y, double J[MODEL_NSTATES][MODEL_NSTATES],
                          double Jin[MODEL_NSTATES][MODEL_NINPUTS]);
void model_outputs(const Model *m, const ModelTrajectory *tr, double t, const ModelInputs *now_inputs,
                   const ModelReference *ref, const double *y, ModelOutputs *out);
void model_outputs_partials(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                            const double *y, ModelOutputPartials *d);
/* Co-Simulation's partials hold the solver's state, not the Model Exchange
 * state: re-expresses d (computed at fixed ME states) for the inputs. */
void model_hold_state(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                      const double *y, ModelOutputPartials *d);
/* A natural magnitude of each state, for absolute tolerances and nominals. */
void model_scales(const Model *m, const ModelInputs *in, const double *y, double *scale);
/* Warnings once per crossing: flags holds what was crossed; warn(ctx, text)
 * is called for each new crossing at time t.  Returns the number issued. */
int model_warnings(const Model *m, const ModelOutputs *o, unsigned *flags, double t,
                   void (*warn)(void *ctx, const char *text), void *ctx);
/* What the root function i means, for the message of an early return. */
const char *model_root_name(int i);

#endif
