/* What the files of the instance core share (not an interface: core_api.h
 * is).  The core is one job per file:
 *   instance.c        the variable table, logging, defaults, the model and
 *                     solver, the life cycle, initialisation, reset, the clock
 *   outputs.c         the point a state is evaluated at, its outputs, warnings
 *   variables.c       getters and setters, the inputs as a trajectory
 *   cs_step.c         the Co-Simulation step
 *   model_exchange.c  Model Exchange
 *   partials.c        directional derivatives
 *   fmu_state.c       the FMU state and its blob */
#ifndef CORE_INTERNAL_H
#define CORE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "core_api.h"
#include "model_api.h"
#include "solver.h"
#include "text.h"
#include "instance_state.h"

typedef struct {
    uint32_t magic;
    DynState s;
} SavedState;

struct Instance {
    DynState s;
    Model model;
    int model_valid; /* model was built from s.params */
    Solver *solver;  /* Co-Simulation only */
    struct StepContext *ctx; /* what the solver's callbacks see */
    int early_return_allowed;
    char *name;
    InstLogger logger;
    void *env;
    int log_enabled[INST_N_LOG_CATEGORIES];
    char msg[1024];
};

/* The solver's callbacks: the trajectory of the step being integrated. */
typedef struct StepContext {
    const Model *model;
    ModelTrajectory traj;
    ModelReference ref; /* what the solver's state refers to */
    int watch_early;    /* the early-return roots are watched (FMI 3, earlyReturnAllowed) */
    /* Co-Simulation: traj is known to lie in the model's domain from its
     * first step's start up to here (model_check_interval, cs_step.c), so
     * that a step that continues it inside that span checks nothing again */
    double checked_until;
} StepContext;

/* The binding's table of every variable, sorted by value reference. */
extern const VarInfo core_var_table[];
extern const size_t core_nvars;

/* ---- instance.c */
void core_log_message(Instance *c, InstStatus status, int category, const char *fmt, ...) INST_PRINTF(4, 5);
#define LOG_ERR(c, ...) core_log_message((c), INST_ERROR, LOG_ERROR, __VA_ARGS__)
#define LOG_DISCARD(c, ...) core_log_message((c), INST_DISCARD, LOG_DISCARD, __VA_ARGS__)
#define LOG_WARN(c, ...) core_log_message((c), INST_WARNING, LOG_WARNING, __VA_ARGS__)
#define LOG_EVENT(c, ...) core_log_message((c), INST_OK, LOG_EVENTS, __VA_ARGS__)
/* routine solver work, repeated at every step whose inputs jump: only for a
 * user who names its category (or logAll), never from loggingOn alone */
#define LOG_RESTART(c, ...) core_log_message((c), INST_OK, LOG_RESTARTS, __VA_ARGS__)
const VarInfo *core_find_var(unsigned vr);
/* Where a stored variable lives in a state (NULL for the computed locals). */
char *core_var_address(DynState *s, const VarInfo *v);
double core_stored_value(DynState *s, const VarInfo *v);
/* The variable of a value reference of that type, or NULL (logged). */
const VarInfo *core_lookup(Instance *c, const char *fn, unsigned vr, VarType type);
int core_build_model(const DynState *s, Model *m, char *msg, size_t len);
/* Co-Simulation: the solver made for the model's split of its states. */
InstStatus core_fit_solver(Instance *c, const char *fn);
InstStatus core_ensure_model(Instance *c, const char *fn);
/* The outputs up to date, the model built first (after
 * core_me_settle_inputs, where the API's entry calls it). */
InstStatus core_refresh_outputs(Instance *c, const char *fn);
/* The FMU's clock: a multiple of 2^(e - 40) where 2^e is the time's
 * magnitude (at least 1 s). */
double core_clock_resolution(double t);

/* ---- outputs.c */
/* Where a state is evaluated: the trajectory, the instant, the state there
 * in the interface's form and what it refers to (core_evaluation_point). */
typedef struct {
    ModelTrajectory tr;
    double t;
    double y[MODEL_NSTATES];
    ModelReference ref;
} EvalPoint;
EvalPoint core_evaluation_point(const Model *m, const DynState *s);
ModelTrajectory core_output_trajectory(const DynState *s, double *t);
void core_initial_state(const Model *m, int kind, const ModelInputs *in, double y[MODEL_NSTATES],
                        ModelReference *ref);
int core_compute_outputs_checked(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters,
                                 int inputs_checked, char *msg, size_t len);
int core_compute_outputs(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters, char *msg,
                         size_t len);
InstStatus core_update_outputs(Instance *c, const char *fn);
InstStatus core_check_warnings(Instance *c, double t);

/* The physical state y at t on tr (referring to ref) as Model Exchange
 * measures it after an event there: the offsets (model_me_offsets) and y
 * less them (x may be y). */
void core_me_measure(const Model *m, const ModelTrajectory *tr, double t, const ModelReference *ref,
                     const double y[MODEL_NSTATES], double offset[MODEL_NSTATES], double x[MODEL_NSTATES]);
/* The physical state in s->y (s->me_offset 0) re-expressed as Model
 * Exchange holds it, measured from the offsets at s's time and inputs. */
void core_me_measure_from_here(const Model *m, DynState *s);
/* Model Exchange's states as the environment holds them, at the point p
 * (before initialisation, the initial state's). */
void core_me_states(const DynState *s, const EvalPoint *p, const Model *m, double x[MODEL_NSTATES]);

/* ---- variables.c */
void core_me_inputs_set(DynState *s, const ModelTrajectory *before);
void core_me_settle_inputs(Instance *c);

#endif
