/* The version-neutral instance core: parameters, inputs, outputs, the
 * stepping policy (the FMU's clock, the continuation test, Discard), Model
 * Exchange's states and derivatives, directional derivatives, the FMU
 * state and its blob, and logging through a callback it is given.  The
 * FMI 2 and FMI 3 shims only translate signatures, check the call-state
 * masks of their standard and map the statuses; every rule about values
 * lives here.  An instance owns all it uses: no global mutable state. */
#ifndef CORE_API_H
#define CORE_API_H

#include <stddef.h>
#include <stdio.h> /* __MINGW_PRINTF_FORMAT, where there is one */

typedef enum { INST_OK, INST_WARNING, INST_DISCARD, INST_ERROR } InstStatus;
typedef enum { KIND_CO_SIMULATION, KIND_MODEL_EXCHANGE } InstKind;

/* The modes of both standards' state machines, as bits (the shims build
 * their masks from them). */
typedef enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INIT = 1 << 1,
    MODE_STEP_COMPLETE = 1 << 2, /* Co-Simulation */
    MODE_STEP_FAILED = 1 << 3,   /* Co-Simulation, after fmi2Discard */
    MODE_EVENT = 1 << 4,         /* Model Exchange */
    MODE_CONTINUOUS = 1 << 5,    /* Model Exchange */
    MODE_TERMINATED = 1 << 6
} InstMode;
#define MODE_ANY 0x7f
#define MODE_CS_RUNNING (MODE_STEP_COMPLETE | MODE_STEP_FAILED)
#define MODE_ME_RUNNING (MODE_EVENT | MODE_CONTINUOUS)
#define MODE_RUNNING (MODE_CS_RUNNING | MODE_ME_RUNNING) /* FMI 3's super state Initialized */

/* Log categories, the same table for the runtime and both model descriptions. */
#define INST_LOG_CATEGORIES(C)                                                                    \
    C(LOG_EVENTS, "logEvents", "Events, step events and early returns")                           \
    C(LOG_RESTARTS, "logSolverRestarts",                                                          \
      "Co-Simulation's solver restarts at input discontinuities (one per such step: off unless named)") \
    C(LOG_WARNING, "logStatusWarning", "Breakdown field, lost film tension, inputs outside the domain") \
    C(LOG_DISCARD, "logStatusDiscard", "Steps refused or failed (the FMU stays at the step's start)")  \
    C(LOG_ERROR, "logStatusError", "Refused calls, parameters and states")                        \
    C(LOG_ALL, "logAll", "Everything")
#define INST_LOG_ENUM(id, name, description) id,
enum { INST_LOG_CATEGORIES(INST_LOG_ENUM) INST_N_LOG_CATEGORIES };
extern const char *const INST_LOG_CATEGORY_NAMES[INST_N_LOG_CATEGORIES];

/* The logger the shim gives: the message is finished text. */
typedef void (*InstLogger)(void *env, const char *instance_name, InstStatus status, const char *category,
                           const char *message);

typedef struct Instance Instance;

/* printf-style checking of the messages: GNU's formats (%zu), also with
 * mingw-w64, whose C99 printf the build selects (__USE_MINGW_ANSI_STDIO) */
#if defined(__MINGW_PRINTF_FORMAT)
#define INST_PRINTF(f, a) __attribute__((format(__MINGW_PRINTF_FORMAT, f, a)))
#elif defined(__GNUC__)
#define INST_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define INST_PRINTF(f, a)
#endif

/* What a step did. */
typedef struct {
    int early_return;            /* stopped before t + h at a root (FMI 3, earlyReturnAllowed) */
    int terminate;               /* the step would pass stopTime */
    double last_successful_time; /* where the FMU is now */
} InstStepResult;

/* The most events of the model (impacts, contacts) one Co-Simulation step
 * may hold: beyond it the events chatter and the step is refused. */
#define INST_MAX_EVENTS_PER_STEP 10000

/* Capabilities, for the shims and the model descriptions alike. */
#define INST_CAN_GET_SET_STATE 1
#define INST_CAN_SERIALIZE_STATE 1
#define INST_PROVIDES_DIRECTIONAL_DERIVATIVES 1
#define INST_CAN_HANDLE_VARIABLE_STEP 1
#define INST_CAN_RETURN_EARLY 1
#define INST_NEEDS_COMPLETED_INTEGRATOR_STEP 1

/* The value reference of the independent variable, time (declared by FMI 3). */
#define INST_TIME_VR 0u

/* The identifier of this binary's interface (the table and the state
 * layout), as the build computed it. */
extern const char INST_TOKEN[];

/* A new instance, or NULL (logged) when the token is not this binary's.
 * env (env_size bytes) is copied into the instance and its copy is what
 * the logger receives: the shim's callbacks live as long as the instance. */
Instance *inst_new(InstKind kind, const char *name, const char *token, InstLogger logger, const void *env,
                   size_t env_size, int logging_on, int early_return_allowed, const char *function);
void inst_free(Instance *c);
/* Logging of a function the shim refuses (mode, arguments), or NULL-safe. */
void inst_log_error(Instance *c, const char *fmt, ...) INST_PRINTF(2, 3);
/* The FMI 2 names of the modes, as the core's messages use them. */
const char *inst_mode_name(InstMode m);

/* Which calls a standard allows: the interfaces (bits) and the modes. */
#define INST_CS (1 << 8)
#define INST_ME (1 << 9)
#define INST_BOTH (INST_CS | INST_ME)
typedef struct {
    int interfaces; /* INST_CS, INST_ME or INST_BOTH */
    int modes;
} InstAllowed;
/* Whether function fn is allowed now by the shim's table entry a; if not,
 * logs why (the other interface's function, or "fn is not allowed in
 * <where> '<mode_text(mode)>'" in the standard's own words) and returns 0.
 * NULL instances are refused silently. */
int inst_allowed(Instance *c, const char *fn, InstAllowed a, const char *where, const char *(*mode_text)(InstMode));

InstStatus inst_set_debug_logging(Instance *c, const char *fn, int on, size_t n, const char *const categories[]);
InstStatus inst_setup(Instance *c, const char *fn, int tolerance_defined, double tolerance, double start,
                      int stop_defined, double stop);
InstStatus inst_enter_init(Instance *c);
InstStatus inst_exit_init(Instance *c, const char *fn);
InstStatus inst_terminate(Instance *c);
InstStatus inst_reset(Instance *c);

/* Values by value reference, Real (Float64), Integer (Int32) and Boolean
 * (as int); all or nothing when set. */
InstStatus inst_get_real(Instance *c, const char *fn, const unsigned vr[], size_t n, double value[]);
InstStatus inst_get_int(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[]);
InstStatus inst_get_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[]);
InstStatus inst_set_real(Instance *c, const char *fn, const unsigned vr[], size_t n, const double value[]);
InstStatus inst_set_int(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[]);
InstStatus inst_set_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[]);
/* A reference the shim cannot find a type for: says what it is. */
InstStatus inst_no_such_variables(Instance *c, const char *fn, const char *type, const unsigned vr[], size_t n);

/* Co-Simulation. */
InstStatus inst_do_step(Instance *c, const char *fn, double t, double h, InstStepResult *result);
double inst_last_successful_time(const Instance *c);
int inst_terminated(const Instance *c);

/* Model Exchange. */
InstStatus inst_set_time(Instance *c, double t);
InstStatus inst_set_states(Instance *c, const char *fn, const double x[], size_t n);
InstStatus inst_get_states(Instance *c, const char *fn, double x[], size_t n);
InstStatus inst_get_derivatives(Instance *c, const char *fn, double dx[], size_t n);
InstStatus inst_get_nominals(Instance *c, const char *fn, double nominal[], size_t n);
InstStatus inst_get_event_indicators(Instance *c, const char *fn, double z[], size_t n);
size_t inst_number_of_states(void);
size_t inst_number_of_event_indicators(void);
InstStatus inst_enter_event_mode(Instance *c);
/* The event update: whether the continuous states changed (they are
 * re-expressed when the inputs jumped), and the other flags. */
InstStatus inst_update_discrete(Instance *c, int *states_changed, int *nominals_changed, int *terminate,
                                int *next_time_defined, double *next_time);
InstStatus inst_enter_continuous(Instance *c);
InstStatus inst_completed_integrator_step(Instance *c, int *enter_event_mode, int *terminate);

/* Partial derivatives of unknowns (outputs; in Model Exchange also state
 * derivatives) with respect to knowns (inputs; in Model Exchange also
 * states), analytic: sensitivity = J seed. */
InstStatus inst_directional_derivative(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                                       const unsigned knowns[], size_t n_knowns, const double seed[],
                                       double sensitivity[]);

/* FMU states: taken, restored (validated), freed, serialized. */
InstStatus inst_get_state(Instance *c, const char *fn, void **state);
InstStatus inst_set_state(Instance *c, const char *fn, const void *state);
InstStatus inst_free_state(Instance *c, const char *fn, void **state);
InstStatus inst_serialized_size(Instance *c, const char *fn, const void *state, size_t *size);
InstStatus inst_serialize(Instance *c, const char *fn, const void *state, unsigned char *buffer, size_t size);
InstStatus inst_deserialize(Instance *c, const char *fn, const unsigned char *buffer, size_t size, void **state);

#endif
