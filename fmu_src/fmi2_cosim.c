/* FMI 2.0 Co-Simulation layer of ConstantForceDEA.
 *
 * Shape (after the Modelica Reference-FMUs): a table of the modes each
 * function is allowed in, a check at the top of every call, and an explicit
 * log message for every status other than fmi2OK.  An illegal call returns
 * fmi2Error and leaves the instance exactly as it was, so that a master can
 * go on after it.  Everything an instance owns is in its Instance struct:
 * there is no global mutable state.
 *
 * The dynamic state that fmi2GetFMUstate saves and the serialized blob holds
 * is DynState: plain data, no pointers. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "cvode_driver.h"
#include "dea_model.h"
#include "model_variables.h"

#ifndef DEA_GUID
#error "DEA_GUID must be defined by the build (it follows from model_variables.h)"
#endif

/* ---- modes and the state-mask table ---------------------------------- */

typedef enum {
    M_INSTANTIATED = 1 << 0,
    M_INIT = 1 << 1,
    M_STEP_COMPLETE = 1 << 2,
    M_STEP_FAILED = 1 << 3,
    M_TERMINATED = 1 << 4
} Mode;

#define M_ANY (M_INSTANTIATED | M_INIT | M_STEP_COMPLETE | M_STEP_FAILED | M_TERMINATED)
#define M_RUNNING (M_STEP_COMPLETE | M_STEP_FAILED)
/* fmi2DoStep is also accepted after fmi2Discard, so that a master can retry
 * with a smaller step (the FMU stays at the start of the failed step). */
#define ALLOWED_DO_STEP M_RUNNING
#define ALLOWED_SET_INPUT (M_INSTANTIATED | M_INIT | M_RUNNING)
#define ALLOWED_SET_PARAMETER (M_INSTANTIATED | M_INIT)
#define ALLOWED_GET M_ANY
#define ALLOWED_SETUP M_INSTANTIATED
#define ALLOWED_ENTER_INIT M_INSTANTIATED
#define ALLOWED_EXIT_INIT M_INIT
#define ALLOWED_TERMINATE (M_INIT | M_RUNNING)
#define ALLOWED_STATUS (M_RUNNING | M_TERMINATED)

static const char *mode_name(int mode)
{
    switch (mode) {
    case M_INSTANTIATED: return "instantiated";
    case M_INIT: return "initialization mode";
    case M_STEP_COMPLETE: return "step complete";
    case M_STEP_FAILED: return "step failed";
    case M_TERMINATED: return "terminated";
    default: return "unknown";
    }
}

/* ---- log categories -------------------------------------------------- */

enum { LOG_EVENTS, LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_ALL, N_LOG_CATEGORIES };
static const char *const LOG_CATEGORY_NAMES[N_LOG_CATEGORIES] = {
    "logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logAll"};

/* ---- the instance ---------------------------------------------------- */

#define STATE_MAGIC 0x44454153u /* "DEAS" */
#define BLOB_MAGIC 0x44454142u  /* "DEAB" */
#define BLOB_FORMAT 1u

typedef struct {
    DeaParams params;
    DeaInputs inputs;
    DeaOutputs outputs;
    double y[DEA_NSTATES];
    DeaChargeRef charge_ref; /* the configuration the charge deficit in y refers to */
    double time;
    double start_time, stop_time, rtol;
    int stop_time_defined;
    int mode;
    /* outputs are evaluated at tau_out past the anchor of the last step's
     * trajectory after a step, and at the inputs (tau_out = 0) once x, v or a
     * has been set */
    double tau_out;
    int outputs_dirty;
    int stale_warned; /* "outputs not updated" said once until the inputs change */
    /* the last step's trajectory, to tell a continuation from a jump */
    DeaTrajectory last_traj; /* on the FMU's clock, as the solver sees it */
    double last_h;           /* clock length of the last step */
    int restart_pending;
    int over_breakdown, tension_lost; /* for one warning per crossing */
    int terminated;
    double last_successful_time;
} DynState;

typedef struct {
    uint32_t magic;
    DynState s;
} SavedState;

typedef struct {
    DynState s;
    DeaModel model;
    int model_valid; /* model was built from s.params */
    CvodeDriver solver;
    int solver_ready;
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    int log_enabled[N_LOG_CATEGORIES];
    char msg[1024];
} Instance;

/* Hands a finished text to the logger.  The logger treats its message as a
 * format and some loggers (ctypes ones) pass no arguments along: the text is
 * the format itself, with any '%' taken out. */
static void log_raw(fmi2CallbackLogger logger, fmi2ComponentEnvironment env, const char *name,
                    fmi2Status status, const char *category, char *text)
{
    for (char *p = text; *p; ++p)
        if (*p == '%') *p = ' ';
    logger(env, name ? name : "", status, category, text);
}

static void log_message(Instance *c, fmi2Status status, int category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static void log_message(Instance *c, fmi2Status status, int category, const char *fmt, ...)
{
    if (!c || !c->logger) return;
    if (!c->log_enabled[category] && !c->log_enabled[LOG_ALL]) return;
    char text[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    log_raw(c->logger, c->env, c->name, status, LOG_CATEGORY_NAMES[category], text);
}

#define LOG_ERR(c, ...) log_message((c), fmi2Error, LOG_ERROR, __VA_ARGS__)
#define LOG_DISCARD(c, ...) log_message((c), fmi2Discard, LOG_DISCARD, __VA_ARGS__)
#define LOG_WARN(c, ...) log_message((c), fmi2Warning, LOG_WARNING, __VA_ARGS__)
#define LOG_EVENT(c, ...) log_message((c), fmi2OK, LOG_EVENTS, __VA_ARGS__)

/* Every function starts here: a NULL instance or a call in the wrong mode
 * is refused with a message. */
static int allowed(Instance *c, const char *fn, int modes)
{
    if (!c) return 0;
    if (c->s.mode & modes) return 1;
    LOG_ERR(c, "%s is not allowed in mode '%s'", fn, mode_name(c->s.mode));
    return 0;
}

#define CHECK_ALLOWED(fn, modes)                                  \
    Instance *c = (Instance *)component;                          \
    if (!allowed(c, fn, modes)) return fmi2Error

#define CHECK_ARRAY(fn, ptr, n)                                               \
    do {                                                                      \
        if ((n) > 0 && (ptr) == NULL) {                                       \
            LOG_ERR(c, "%s: %s is NULL but %zu values were asked for", fn, #ptr, \
                    (size_t)(n));                                             \
            return fmi2Error;                                                 \
        }                                                                     \
    } while (0)

/* ---- variable lookup ------------------------------------------------- */

static const VarInfo *find_var(fmi2ValueReference vr)
{
    size_t lo = 0, hi = DEA_NVARS; /* the table is sorted by value reference */
    while (lo < hi) {
        const size_t mid = (lo + hi) / 2;
        if (DEA_VAR_TABLE[mid].vr == vr) return &DEA_VAR_TABLE[mid];
        if (DEA_VAR_TABLE[mid].vr < vr) lo = mid + 1;
        else hi = mid;
    }
    return NULL;
}

static char *var_address(Instance *c, const VarInfo *v)
{
    switch (v->causality) {
    case VC_INPUT: return (char *)&c->s.inputs + v->offset;
    case VC_OUTPUT: return (char *)&c->s.outputs + v->offset;
    default: return (char *)&c->s.params + v->offset;
    }
}

static const char *type_name(VarType t)
{
    return t == VT_REAL ? "Real" : t == VT_INTEGER ? "Integer" : "Boolean";
}

static const VarInfo *lookup(Instance *c, const char *fn, fmi2ValueReference vr, VarType type)
{
    const VarInfo *v = find_var(vr);
    if (!v) {
        LOG_ERR(c, "%s: unknown value reference %u", fn, (unsigned)vr);
        return NULL;
    }
    if (v->type != type) {
        LOG_ERR(c, "%s: value reference %u (%s) is a %s, not a %s", fn, (unsigned)vr, v->name,
                type_name(v->type), type_name(type));
        return NULL;
    }
    return v;
}

/* ---- defaults, model and outputs ------------------------------------- */

static void set_defaults(DynState *s)
{
    memset(s, 0, sizeof *s);
    for (size_t i = 0; i < DEA_NVARS; ++i) {
        const VarInfo *v = &DEA_VAR_TABLE[i];
        if (v->causality == VC_OUTPUT) continue;
        char *base = v->causality == VC_INPUT ? (char *)&s->inputs : (char *)&s->params;
        if (v->type == VT_REAL) *(double *)(base + v->offset) = v->start;
        else *(int *)(base + v->offset) = (int)v->start;
    }
    s->mode = M_INSTANTIATED;
    s->rtol = DEA_DEFAULT_TOLERANCE;
    s->outputs_dirty = 1;
    s->restart_pending = 1;
}

static fmi2Status ensure_model(Instance *c, const char *fn)
{
    if (c->model_valid) return fmi2OK;
    if (dea_model_build(&c->s.params, &c->model, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
        return fmi2Error;
    }
    c->model_valid = 1;
    return fmi2OK;
}

static SolverLimits solver_limits(const DeaParams *p)
{
    return (SolverLimits){p->solver.max_steps, p->solver.max_order, p->solver.max_err_test_fails,
                          p->solver.max_conv_fails, p->solver.h_max};
}

static int voltage_usable(Instance *c, double V_B, double x_max, char *msg, size_t len);

/* Checks that the inputs are usable at tau = 0 (finite, x in the domain, V_B
 * within the voltage the model can represent there). */
static int inputs_usable(Instance *c, const DeaInputs *in, char *msg, size_t len)
{
    if (!isfinite(in->V_B)) return snprintf(msg, len, "input V_B = %g V is not finite", in->V_B), 0;
    if (!isfinite(in->v)) return snprintf(msg, len, "input v = %g m/s is not finite", in->v), 0;
    if (!isfinite(in->a)) return snprintf(msg, len, "input a = %g m/s2 is not finite", in->a), 0;
    if (dea_position_check(&c->model, in->x, "input x", msg, len) != 0) return 0;
    return voltage_usable(c, in->V_B, in->x, msg, len);
}

/* |V_B| within the limit at positions up to x_max. */
static int voltage_usable(Instance *c, double V_B, double x_max, char *msg, size_t len)
{
    const double limit = dea_voltage_limit(&c->model, x_max);
    if (fabs(V_B) <= limit) return 1;
    snprintf(msg, len,
             "input V_B = %s V is out of range: allowed range is [-%s, %s] V at x up to %s m (beyond it "
             "the Maxwell force of eq. 7, the power V_B^2 / R_E or V_B^2 / R_L or the stored energy C V_B^2 / 2 "
             "exceeds 2^1000)",
             DEA_NUM(V_B), DEA_BOUND(limit), DEA_BOUND(limit), DEA_NUM(x_max));
    return 0;
}

/* Whether two values of an input are the same up to rounding: within
 * CONTINUATION_ULPS units in the last place of the magnitude the value is
 * computed from (a master that interpolates a constant between table rows,
 * or evaluates a profile with another formula, lands a few ulps away). */
#define CONTINUATION_ULPS 16.0
static double rounding_tolerance(double magnitude) { return CONTINUATION_ULPS * DBL_EPSILON * magnitude; }
static int same_to_rounding(double a, double b, double magnitude)
{
    return fabs(a - b) <= rounding_tolerance(magnitude);
}

/* The point the outputs are evaluated at: on the last step's trajectory at
 * tau_out after a step, at the inputs once x, v or a has been set (tau_out
 * is then 0); V_B as set. */
typedef struct {
    double x, a, V_B;
} OutputPoint;

static OutputPoint output_point(const DynState *s)
{
    OutputPoint pt = {s->inputs.x, s->inputs.a, s->inputs.V_B};
    if (s->tau_out > 0.0) {
        const DeaTrajectory *tr = &s->last_traj;
        pt.x = dea_trajectory_position(tr, tr->t0 + s->tau_out);
        pt.a = tr->a0;
    }
    return pt;
}

/* Every Real output finite, or -1 with a message that names the first one
 * that is not and where. */
static int outputs_finite(const DeaOutputs *o, const OutputPoint *pt, char *msg, size_t len)
{
    for (size_t i = 0; i < DEA_NVARS; ++i) {
        const VarInfo *v = &DEA_VAR_TABLE[i];
        if (v->causality != VC_OUTPUT || v->type != VT_REAL) continue;
        const double value = *(const double *)((const char *)o + v->offset);
        if (isfinite(value)) continue;
        snprintf(msg, len,
                 "output %s = %g is not finite at x = %s m, V_B = %s V, a = %s m/s2: the computation "
                 "overflows there, outside the model's domain",
                 v->name, value, DEA_NUM(pt->x), DEA_NUM(pt->V_B), DEA_NUM(pt->a));
        return -1;
    }
    return 0;
}

/* The outputs of state s (its mode, inputs, solver state and trajectory),
 * with the model already built; before initialisation they show the initial
 * state at the inputs.  Returns 0, or -1 with msg (inputs outside the
 * domain, or an output that would not be finite). */
static int compute_outputs(Instance *c, const DynState *s, DeaOutputs *out, char *msg, size_t len)
{
    const OutputPoint pt = output_point(s);
    DeaInputs at = s->inputs;
    at.x = pt.x, at.a = pt.a, at.V_B = pt.V_B;
    if (!inputs_usable(c, &at, msg, len)) return -1;
    double y0[DEA_NSTATES];
    const double *y = s->y;
    DeaChargeRef ref = s->charge_ref;
    if (s->mode & (M_INSTANTIATED | M_INIT)) {
        dea_initial_state(&c->model, &at, y0);
        y = y0;
        ref = (DeaChargeRef){at.x, at.V_B};
    }
    DeaOutputs o = s->outputs;
    dea_outputs(&c->model, pt.x, pt.a, pt.V_B, y, &ref, &o);
    if (outputs_finite(&o, &pt, msg, len) != 0) return -1;
    const SolverStats st = cvd_stats(&c->solver);
    o.solver_steps = (int)st.steps;
    o.solver_rhs_evals = (int)st.rhs_evals;
    o.solver_jac_evals = (int)st.jac_evals;
    o.solver_restarts = (int)st.restarts;
    *out = o;
    return 0;
}

/* Brings the outputs up to date.  Returns fmi2OK, or fmi2Error (bad
 * parameters) or fmi2Warning (inputs outside the domain, or outputs that
 * would not be finite: the outputs keep their last values rather than turn
 * NaN, and the message says why). */
static fmi2Status update_outputs(Instance *c, const char *fn)
{
    if (!c->s.outputs_dirty) return fmi2OK;
    if (ensure_model(c, fn) != fmi2OK) return fmi2Error;
    if (compute_outputs(c, &c->s, &c->s.outputs, c->msg, sizeof c->msg) != 0) {
        if (!c->s.stale_warned) LOG_WARN(c, "%s: outputs not updated: %s", fn, c->msg);
        c->s.stale_warned = 1;
        return fmi2Warning;
    }
    c->s.outputs_dirty = 0;
    return fmi2OK;
}

/* One warning per crossing of the breakdown field and of lost tension. */
static fmi2Status check_warnings(Instance *c)
{
    fmi2Status status = fmi2OK;
    const DeaOutputs *o = &c->s.outputs;
    const int over = fabs(o->E_field) > c->model.E_breakdown;
    if (over && !c->s.over_breakdown) {
        LOG_WARN(c, "t = %.9g s: electric field %.6g V/m exceeds film.E_breakdown = %.6g V/m", c->s.time,
                 fabs(o->E_field), c->model.E_breakdown);
        status = fmi2Warning;
    }
    c->s.over_breakdown = over;
    const int lost = o->F_f <= 0.0;
    if (lost && !c->s.tension_lost) {
        LOG_WARN(c,
                 "t = %.9g s: film force F_f = %.6g N <= 0: the membrane has lost tension and would "
                 "wrinkle; the model no longer holds",
                 c->s.time, o->F_f);
        status = fmi2Warning;
    }
    c->s.tension_lost = lost;
    return status;
}

/* ---- inquiry --------------------------------------------------------- */

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    CHECK_ALLOWED("fmi2SetDebugLogging", M_ANY);
    CHECK_ARRAY("fmi2SetDebugLogging", categories, nCategories);
    if (nCategories == 0) {
        for (int k = 0; k < N_LOG_CATEGORIES; ++k) c->log_enabled[k] = loggingOn ? 1 : 0;
        return fmi2OK;
    }
    for (size_t i = 0; i < nCategories; ++i) {
        int found = -1;
        for (int k = 0; k < N_LOG_CATEGORIES; ++k)
            if (categories[i] && strcmp(categories[i], LOG_CATEGORY_NAMES[k]) == 0) found = k;
        if (found < 0) {
            LOG_ERR(c, "fmi2SetDebugLogging: unknown log category '%s'",
                    categories[i] ? categories[i] : "(NULL)");
            return fmi2Error;
        }
        c->log_enabled[found] = loggingOn ? 1 : 0;
    }
    return fmi2OK;
}

/* ---- life cycle ------------------------------------------------------ */

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation, (void)visible;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;
    const char *name = instanceName ? instanceName : "";
    char text[512];
    if (fmuType != fmi2CoSimulation) {
        snprintf(text, sizeof text, "fmi2Instantiate: fmuType %d refused: ConstantForceDEA supports "
                 "Co-Simulation (fmi2CoSimulation = 1) only", (int)fmuType);
        if (logger) log_raw(logger, env, name, fmi2Error, "logStatusError", text);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, DEA_GUID) != 0) {
        snprintf(text, sizeof text, "fmi2Instantiate: GUID '%.100s' does not match this binary's '%s'",
                 fmuGUID ? fmuGUID : "(NULL)", DEA_GUID);
        if (logger) log_raw(logger, env, name, fmi2Error, "logStatusError", text);
        return NULL;
    }
    Instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->name = malloc(strlen(name) + 1);
    if (!c->name) {
        free(c);
        return NULL;
    }
    strcpy(c->name, name);
    c->logger = logger;
    c->env = env;
    c->log_enabled[LOG_WARNING] = c->log_enabled[LOG_DISCARD] = c->log_enabled[LOG_ERROR] = 1;
    if (loggingOn) c->log_enabled[LOG_EVENTS] = 1;
    set_defaults(&c->s);
    if (cvd_create(&c->solver, &c->model, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "fmi2Instantiate: %s", c->msg);
        cvd_free(&c->solver);
        free(c->name);
        free(c);
        return NULL;
    }
    return c;
}

FMI2_Export void fmi2FreeInstance(fmi2Component component)
{
    Instance *c = (Instance *)component;
    if (!c) return;
    cvd_free(&c->solver);
    free(c->name);
    free(c);
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    CHECK_ALLOWED("fmi2SetupExperiment", ALLOWED_SETUP);
    if (toleranceDefined && !(tolerance >= 1e-14 && tolerance <= 0.1)) {
        LOG_ERR(c, "fmi2SetupExperiment: tolerance = %g is out of range: allowed range is [1e-14, 0.1]",
                tolerance);
        return fmi2Error;
    }
    if (!isfinite(startTime)) {
        LOG_ERR(c, "fmi2SetupExperiment: startTime = %g is not finite", startTime);
        return fmi2Error;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        LOG_ERR(c, "fmi2SetupExperiment: stopTime = %g is out of range: allowed range is [startTime = %g, inf)",
                stopTime, startTime);
        return fmi2Error;
    }
    c->s.rtol = toleranceDefined ? tolerance : DEA_DEFAULT_TOLERANCE;
    c->s.start_time = c->s.time = startTime;
    c->s.stop_time_defined = stopTimeDefined ? 1 : 0;
    c->s.stop_time = stopTime;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component component)
{
    CHECK_ALLOWED("fmi2EnterInitializationMode", ALLOWED_ENTER_INIT);
    c->s.mode = M_INIT;
    c->s.outputs_dirty = 1;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component component)
{
    CHECK_ALLOWED("fmi2ExitInitializationMode", ALLOWED_EXIT_INIT);
    if (ensure_model(c, "fmi2ExitInitializationMode") != fmi2OK) return fmi2Error;
    if (!inputs_usable(c, &c->s.inputs, c->msg, sizeof c->msg)) {
        LOG_ERR(c, "fmi2ExitInitializationMode: initial %s", c->msg);
        return fmi2Error;
    }
    /* the initial state is built aside and taken only if every output is
     * finite: otherwise the instance stays in initialisation, fixable */
    DynState next = c->s;
    dea_initial_state(&c->model, &next.inputs, next.y);
    next.charge_ref = (DeaChargeRef){next.inputs.x, next.inputs.V_B};
    next.time = next.last_successful_time = next.start_time;
    next.tau_out = 0.0;
    next.restart_pending = 1;
    next.mode = M_STEP_COMPLETE;
    if (compute_outputs(c, &next, &next.outputs, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "fmi2ExitInitializationMode: the initial state is refused: %s", c->msg);
        return fmi2Error;
    }
    next.outputs_dirty = 0;
    c->s = next;
    return check_warnings(c);
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component component)
{
    CHECK_ALLOWED("fmi2Terminate", ALLOWED_TERMINATE);
    c->s.mode = M_TERMINATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component component)
{
    CHECK_ALLOWED("fmi2Reset", M_ANY);
    set_defaults(&c->s);
    c->model_valid = 0;
    cvd_clear_stats(&c->solver);
    return fmi2OK;
}

/* ---- getters and setters --------------------------------------------- */

FMI2_Export fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[],
                                   size_t nvr, fmi2Real value[])
{
    CHECK_ALLOWED("fmi2GetReal", ALLOWED_GET);
    CHECK_ARRAY("fmi2GetReal", vr, nvr);
    CHECK_ARRAY("fmi2GetReal", value, nvr);
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr; ++i) {
        const VarInfo *v = lookup(c, "fmi2GetReal", vr[i], VT_REAL);
        if (!v) return fmi2Error;
        if (v->causality == VC_OUTPUT) {
            const fmi2Status s = update_outputs(c, "fmi2GetReal");
            if (s == fmi2Error) return fmi2Error;
            if (s > status) status = s;
        }
        value[i] = *(const double *)var_address(c, v);
        if (!isfinite(value[i])) { /* only an input can be: as the caller set it */
            LOG_WARN(c, "fmi2GetReal: input %s = %g is not finite (as set); fmi2DoStep will refuse it", v->name,
                     value[i]);
            status = fmi2Warning;
        }
    }
    return status;
}

static fmi2Status get_int_like(Instance *c, const char *fn, VarType type,
                               const fmi2ValueReference vr[], size_t nvr, int value[])
{
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr; ++i) {
        const VarInfo *v = lookup(c, fn, vr[i], type);
        if (!v) return fmi2Error;
        if (v->causality == VC_OUTPUT) {
            const fmi2Status s = update_outputs(c, fn);
            if (s == fmi2Error) return fmi2Error;
            if (s > status) status = s;
        }
        value[i] = *(const int *)var_address(c, v);
    }
    return status;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[],
                                      size_t nvr, fmi2Integer value[])
{
    CHECK_ALLOWED("fmi2GetInteger", ALLOWED_GET);
    CHECK_ARRAY("fmi2GetInteger", vr, nvr);
    CHECK_ARRAY("fmi2GetInteger", value, nvr);
    return get_int_like(c, "fmi2GetInteger", VT_INTEGER, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[],
                                      size_t nvr, fmi2Boolean value[])
{
    CHECK_ALLOWED("fmi2GetBoolean", ALLOWED_GET);
    CHECK_ARRAY("fmi2GetBoolean", vr, nvr);
    CHECK_ARRAY("fmi2GetBoolean", value, nvr);
    return get_int_like(c, "fmi2GetBoolean", VT_BOOLEAN, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[],
                                     size_t nvr, fmi2String value[])
{
    CHECK_ALLOWED("fmi2GetString", ALLOWED_GET);
    CHECK_ARRAY("fmi2GetString", vr, nvr);
    CHECK_ARRAY("fmi2GetString", value, nvr);
    if (nvr > 0) {
        LOG_ERR(c, "fmi2GetString: unknown value reference %u (this FMU has no String variables)",
                (unsigned)vr[0]);
        return fmi2Error;
    }
    return fmi2OK;
}

/* Whether a variable may be set now; logs why not. */
static int settable(Instance *c, const char *fn, const VarInfo *v)
{
    if (v->causality == VC_OUTPUT) {
        LOG_ERR(c, "%s: %s is an output and cannot be set", fn, v->name);
        return 0;
    }
    if (v->causality == VC_PARAMETER && !(c->s.mode & ALLOWED_SET_PARAMETER)) {
        LOG_ERR(c, "%s: parameter %s has variability fixed: it can be set only before "
                   "fmi2ExitInitializationMode (mode is '%s')",
                fn, v->name, mode_name(c->s.mode));
        return 0;
    }
    if (v->causality == VC_INPUT && !(c->s.mode & ALLOWED_SET_INPUT)) {
        LOG_ERR(c, "%s: input %s cannot be set in mode '%s'", fn, v->name, mode_name(c->s.mode));
        return 0;
    }
    return 1;
}

/* Stores one value whose checks have passed. */
static void store(Instance *c, const VarInfo *v, double value)
{
    char *addr = var_address(c, v);
    if (v->type == VT_REAL) *(double *)addr = value;
    else *(int *)addr = (int)value;
    if (v->causality == VC_PARAMETER) c->model_valid = 0;
    c->s.outputs_dirty = 1;
    c->s.stale_warned = 0;
    /* a new position, velocity or acceleration starts a new trajectory at
     * the current time; a new voltage does not move the platform */
    if (v->causality == VC_INPUT && v->vr != VR_V_B) c->s.tau_out = 0.0;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[],
                                   size_t nvr, const fmi2Real value[])
{
    CHECK_ALLOWED("fmi2SetReal", M_ANY);
    CHECK_ARRAY("fmi2SetReal", vr, nvr);
    CHECK_ARRAY("fmi2SetReal", value, nvr);
    /* all or nothing: check every entry before storing any */
    for (size_t i = 0; i < nvr; ++i) {
        const VarInfo *v = lookup(c, "fmi2SetReal", vr[i], VT_REAL);
        if (!v || !settable(c, "fmi2SetReal", v)) return fmi2Error;
        if (v->causality == VC_PARAMETER &&
            dea_range_check(v->range, v->name, value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "fmi2SetReal: parameter refused: %s", c->msg);
            return fmi2Error;
        }
    }
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr; ++i) {
        const VarInfo *v = find_var(vr[i]);
        store(c, v, value[i]);
        if (v->causality == VC_INPUT && !isfinite(value[i])) {
            LOG_WARN(c, "fmi2SetReal: input %s = %g is not finite: fmi2DoStep will refuse it",
                     v->name, value[i]);
            status = fmi2Warning;
        }
    }
    return status;
}

static fmi2Status set_int_like(Instance *c, const char *fn, VarType type,
                               const fmi2ValueReference vr[], size_t nvr, const int value[])
{
    for (size_t i = 0; i < nvr; ++i) {
        const VarInfo *v = lookup(c, fn, vr[i], type);
        if (!v || !settable(c, fn, v)) return fmi2Error;
        if (dea_range_check(v->range, v->name, (double)value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; ++i) store(c, find_var(vr[i]), (double)value[i]);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[],
                                      size_t nvr, const fmi2Integer value[])
{
    CHECK_ALLOWED("fmi2SetInteger", M_ANY);
    CHECK_ARRAY("fmi2SetInteger", vr, nvr);
    CHECK_ARRAY("fmi2SetInteger", value, nvr);
    return set_int_like(c, "fmi2SetInteger", VT_INTEGER, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[],
                                      size_t nvr, const fmi2Boolean value[])
{
    CHECK_ALLOWED("fmi2SetBoolean", M_ANY);
    CHECK_ARRAY("fmi2SetBoolean", vr, nvr);
    CHECK_ARRAY("fmi2SetBoolean", value, nvr);
    return set_int_like(c, "fmi2SetBoolean", VT_BOOLEAN, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[],
                                     size_t nvr, const fmi2String value[])
{
    CHECK_ALLOWED("fmi2SetString", M_ANY);
    CHECK_ARRAY("fmi2SetString", vr, nvr);
    CHECK_ARRAY("fmi2SetString", value, nvr);
    if (nvr > 0) {
        LOG_ERR(c, "fmi2SetString: unknown value reference %u (this FMU has no String variables)",
                (unsigned)vr[0]);
        return fmi2Error;
    }
    return fmi2OK;
}

/* ---- co-simulation step ---------------------------------------------- */

/* Rounds a time to the FMU's clock: a multiple of 2^(e - 40) where 2^e is
 * the time's magnitude (at least 1 s). */
static double clock_resolution(double t) { return ldexp(1.0, ilogb(fmax(fabs(t), 1.0)) - 40); }

static double clock_tick(double t)
{
    const double q = clock_resolution(t);
    return rint(t / q) * q;
}

/* Whether the new step's inputs continue the last step's trajectory, so that
 * the solver's history stays valid (no restart).  Every input is treated
 * alike: x and v must equal the end of the last trajectory, a and V_B its
 * values, each up to rounding (same_to_rounding, on the magnitude of the
 * terms the value is computed from) and, for x and v, up to what the
 * platform moves in one tick of the FMU's clock (the last trajectory ran on
 * the clock, the master's profile on its own times).  Within that, a master
 * that interpolates a constant between table rows or evaluates its profile
 * with another formula continues the step; the step then follows the
 * last trajectory, from its own anchor: the solver sees the same polynomial
 * whichever master drives it, and nothing accumulates from step to step.
 * Anything more is a jump, in a as
 * much as in x or V_B: the BDF history of the last trajectory does not
 * describe the new one (a jump in a breaks the smoothness of dC/dt in eq. 4,
 * and the error test on the charge deficit, whose absolute tolerance
 * resolves the current of the slowest stroke, then fails step after step
 * from an order-5 history), so the solver restarts. */
static int continue_last_step(const DynState *s, const DeaTrajectory *tr)
{
    const DeaTrajectory *p = &s->last_traj;
    const double tau = tr->t0 - p->t0; /* the new step starts here on the last trajectory */
    const double x_now = dea_trajectory_position(p, tr->t0);
    const double v_now = dea_trajectory_velocity(p, tr->t0);
    const double tick = clock_resolution(tr->t0);
    const double x_round = fmax(fabs(x_now), fabs(p->x0) + fabs(p->v0 * tau) + fabs(0.5 * p->a0 * tau * tau));
    const double v_round = fmax(fabs(v_now), fabs(p->v0) + fabs(p->a0 * tau));
    return fabs(tr->x0 - x_now) <= rounding_tolerance(x_round) + fabs(v_now) * tick &&
           fabs(tr->v0 - v_now) <= rounding_tolerance(v_round) + fabs(p->a0) * tick &&
           same_to_rounding(tr->a0, p->a0, fmax(fabs(tr->a0), fabs(p->a0))) &&
           same_to_rounding(tr->V_B, p->V_B, fmax(fabs(tr->V_B), fabs(p->V_B)));
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK_ALLOWED("fmi2DoStep", ALLOWED_DO_STEP);
    DynState *s = &c->s;
    const double t = currentCommunicationPoint;
    double h = communicationStepSize;
    if (!(isfinite(h) && h > 0.0)) {
        LOG_ERR(c, "fmi2DoStep: communicationStepSize = %g is out of range: allowed range is (0, inf)", h);
        return fmi2Error;
    }
    if (!(fabs(t - s->time) <= 1e-9 * fmax(1.0, fabs(s->time)))) {
        LOG_ERR(c, "fmi2DoStep: currentCommunicationPoint = %s s is not the FMU's time %s s "
                   "(the last communication point)",
                DEA_NUM(t), DEA_NUM(s->time));
        return fmi2Error;
    }
    /* The solver runs on the FMU's clock, which ticks in 2^-40 of the time's
     * magnitude (about a picosecond per second): masters whose communication
     * points differ only by rounding (k*h in integer nanoseconds, start + n*h,
     * a running sum) give CVODE the same times and so get the same results.
     * The master's own times are what the FMU reports. */
    const double t_end = t + h;
    const double clock_start = clock_tick(t), clock_end = clock_tick(t_end);
    if (!(clock_end > clock_start)) {
        LOG_ERR(c, "fmi2DoStep: communicationStepSize = %s s is below the FMU's clock resolution at t = %s s",
                DEA_NUM(h), DEA_NUM(t));
        return fmi2Error;
    }
    const double h_clock = clock_end - clock_start;
    if (s->stop_time_defined && t_end > s->stop_time + 1e-9 * fmax(1.0, fabs(s->stop_time))) {
        LOG_DISCARD(c, "fmi2DoStep: the step to t = %s s goes past stopTime = %s s", DEA_NUM(t_end),
                    DEA_NUM(s->stop_time));
        s->terminated = 1;
        s->mode = M_STEP_FAILED;
        return fmi2Discard;
    }

    if (!inputs_usable(c, &s->inputs, c->msg, sizeof c->msg)) {
        LOG_DISCARD(c, "fmi2DoStep at t = %s s refused: %s", DEA_NUM(s->time), c->msg);
        s->mode = M_STEP_FAILED;
        return fmi2Discard;
    }
    /* the inputs start a new trajectory here, or continue the last one */
    DeaTrajectory tr = {clock_start, s->inputs.x, s->inputs.v, s->inputs.a, s->inputs.V_B};
    const int continuous = !s->restart_pending && continue_last_step(s, &tr);
    if (continuous) tr = s->last_traj;
    double x_min, x_max;
    dea_trajectory_range(&tr, clock_start, clock_end, &x_min, &x_max);
    if (dea_position_check(&c->model, x_min, "x (smallest position within the step)", c->msg,
                           sizeof c->msg) != 0 ||
        dea_position_check(&c->model, x_max, "x (largest position within the step)", c->msg,
                           sizeof c->msg) != 0 ||
        !voltage_usable(c, s->inputs.V_B, x_max, c->msg, sizeof c->msg)) {
        LOG_DISCARD(c, "fmi2DoStep at t = %s s refused: %s", DEA_NUM(s->time), c->msg);
        s->mode = M_STEP_FAILED;
        return fmi2Discard;
    }

    if (!continuous) {
        /* q is continuous across a jump of x or V_B: re-express the deficit */
        const DeaChargeRef start = {tr.x0, tr.V_B};
        dea_rebase_charge(&c->model, s->y, &s->charge_ref, &start);
        s->charge_ref = start;
        double scale[DEA_NSTATES];
        dea_state_scales(&c->model, &s->inputs, s->y, scale);
        const SolverLimits lim = solver_limits(&s->params);
        if (cvd_restart(&c->solver, clock_start, s->y, scale, s->rtol, &lim, c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "fmi2DoStep: %s", c->msg);
            return fmi2Error;
        }
        LOG_EVENT(c, "t = %s s: solver restarted (inputs discontinuous or state restored)", DEA_NUM(s->time));
        s->restart_pending = 0;
    }

    double y[DEA_NSTATES];
    memcpy(y, s->y, sizeof y); /* the solver advances a copy: s->y stays for a failed step */
    if (cvd_advance(&c->solver, &tr, clock_end, y, c->msg, sizeof c->msg) != 0) {
        /* the FMU stays exactly at the start of the failed step */
        s->restart_pending = 1;
        s->mode = M_STEP_FAILED;
        LOG_DISCARD(c, "fmi2DoStep from t = %s s with h = %s s failed: %s; the FMU stays at "
                       "t = %s s, retry with a smaller step or looser solver limits",
                    DEA_NUM(s->time), DEA_NUM(h), c->msg, DEA_NUM(s->time));
        return fmi2Discard;
    }
    /* the step's end is taken only if the state and every output are finite:
     * an overflow is the model leaving its domain, and the FMU stays at the
     * step's start as for any other refused step */
    DynState next = *s;
    memcpy(next.y, y, sizeof y);
    next.charge_ref = (DeaChargeRef){dea_trajectory_position(&tr, clock_end), tr.V_B};
    next.time = t_end;
    next.last_successful_time = t_end;
    next.last_traj = tr;
    next.last_h = h_clock;
    next.tau_out = clock_end - tr.t0;
    next.mode = M_STEP_COMPLETE;
    int bad = -1;
    for (int i = 0; i < DEA_NSTATES; ++i)
        if (!isfinite(y[i]) && bad < 0) bad = i;
    if (bad >= 0) {
        snprintf(c->msg, sizeof c->msg, "the solver state %d = %g is not finite at the step's end", bad, y[bad]);
    } else if (compute_outputs(c, &next, &next.outputs, c->msg, sizeof c->msg) == 0) {
        next.outputs_dirty = 0;
        next.stale_warned = 0;
        *s = next;
        return check_warnings(c);
    }
    s->restart_pending = 1;
    s->mode = M_STEP_FAILED;
    LOG_DISCARD(c, "fmi2DoStep from t = %s s with h = %s s refused: %s; the FMU stays at t = %s s",
                DEA_NUM(s->time), DEA_NUM(h), c->msg, DEA_NUM(s->time));
    return fmi2Discard;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component component)
{
    CHECK_ALLOWED("fmi2CancelStep", M_ANY);
    LOG_ERR(c, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here, there is nothing to cancel");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component component,
                                                   const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    CHECK_ALLOWED("fmi2SetRealInputDerivatives", M_ANY);
    LOG_ERR(c, "fmi2SetRealInputDerivatives: canInterpolateInputs is false; set the inputs v and a "
               "instead");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    CHECK_ALLOWED("fmi2GetRealOutputDerivatives", M_ANY);
    LOG_ERR(c, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s,
                                     fmi2Status *value)
{
    (void)value;
    CHECK_ALLOWED("fmi2GetStatus", ALLOWED_STATUS);
    LOG_ERR(c, "fmi2GetStatus: status kind %d is not provided (fmi2DoStep never returns fmi2Pending)",
            (int)s);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s,
                                         fmi2Real *value)
{
    CHECK_ALLOWED("fmi2GetRealStatus", ALLOWED_STATUS);
    if (s != fmi2LastSuccessfulTime || !value) {
        LOG_ERR(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided, with a non-NULL value");
        return fmi2Error;
    }
    *value = c->s.last_successful_time;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s,
                                            fmi2Integer *value)
{
    (void)value;
    CHECK_ALLOWED("fmi2GetIntegerStatus", ALLOWED_STATUS);
    LOG_ERR(c, "fmi2GetIntegerStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s,
                                            fmi2Boolean *value)
{
    CHECK_ALLOWED("fmi2GetBooleanStatus", ALLOWED_STATUS);
    if (s != fmi2Terminated || !value) {
        LOG_ERR(c, "fmi2GetBooleanStatus: only fmi2Terminated is provided, with a non-NULL value");
        return fmi2Error;
    }
    *value = c->s.terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s,
                                           fmi2String *value)
{
    (void)value;
    CHECK_ALLOWED("fmi2GetStringStatus", ALLOWED_STATUS);
    LOG_ERR(c, "fmi2GetStringStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

/* ---- FMU state ------------------------------------------------------- */

/* Whether a flag of the state is a flag. */
static int is_flag(int v) { return v == 0 || v == 1; }

/* Checks the content of a state as fmi2SetReal, fmi2SetupExperiment,
 * fmi2ExitInitializationMode and fmi2DoStep check the values it holds:
 * parameter ranges (and, once initialised, the model built from them),
 * a finite solver state inside the domain, finite and ordered times,
 * mode and flags in range, finite outputs.  Inputs may be anything a
 * caller could have set (a non-finite one is refused by the next step).
 * Builds the model into m; returns 0, or -1 with msg. */
static int validate_state(Instance *c, const DynState *s, DeaModel *m, char *msg, size_t len)
{
    if (!(s->mode & M_ANY) || (s->mode & (s->mode - 1)))
        return snprintf(msg, len, "mode %d is not a mode of this FMU", s->mode), -1;
    const int flags[] = {s->stop_time_defined, s->outputs_dirty, s->stale_warned, s->restart_pending,
                         s->over_breakdown, s->tension_lost, s->terminated};
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; ++i)
        if (!is_flag(flags[i])) return snprintf(msg, len, "flag %zu = %d is neither false nor true", i, flags[i]), -1;
    if (!(s->rtol >= 1e-14 && s->rtol <= 0.1))
        return snprintf(msg, len, "tolerance = %g is out of range: allowed range is [1e-14, 0.1]", s->rtol), -1;
    if (!(isfinite(s->start_time) && isfinite(s->time) && isfinite(s->last_successful_time)))
        return snprintf(msg, len, "its times (start %g, now %g, last successful %g s) are not finite", s->start_time,
                        s->time, s->last_successful_time), -1;
    if (!(s->time >= s->start_time && s->last_successful_time >= s->start_time && s->last_successful_time <= s->time))
        return snprintf(msg, len, "its times are out of order: start %s s, now %s s, last successful %s s",
                        DEA_NUM(s->start_time), DEA_NUM(s->time), DEA_NUM(s->last_successful_time)), -1;
    if (s->stop_time_defined && !(isfinite(s->stop_time) && s->stop_time >= s->start_time))
        return snprintf(msg, len, "stopTime = %g is out of range: allowed range is [startTime = %g, inf)",
                        s->stop_time, s->start_time), -1;
    if (!(isfinite(s->tau_out) && s->tau_out >= 0.0 && isfinite(s->last_h) && s->last_h >= 0.0))
        return snprintf(msg, len, "its output time %g s or last step %g s is out of range", s->tau_out, s->last_h), -1;
    for (int i = 0; i < DEA_NSTATES; ++i)
        if (!isfinite(s->y[i])) return snprintf(msg, len, "solver state %d = %g is not finite", i, s->y[i]), -1;
    for (size_t i = 0; i < DEA_NVARS; ++i) {
        const VarInfo *v = &DEA_VAR_TABLE[i];
        const char *base;
        if (v->causality == VC_PARAMETER) base = (const char *)&s->params;
        else if (v->causality == VC_OUTPUT) base = (const char *)&s->outputs;
        else continue;
        const double value = v->type == VT_REAL ? *(const double *)(base + v->offset) : (double)*(const int *)(base + v->offset);
        if (v->causality == VC_PARAMETER) {
            if (dea_range_check(v->range, v->name, value, msg, len) != 0) return -1;
        } else if (!isfinite(value)) {
            return snprintf(msg, len, "output %s = %g is not finite", v->name, value), -1;
        } else if (v->type == VT_INTEGER && value < 0.0) {
            return snprintf(msg, len, "counter %s = %g is out of range: allowed range is integers >= 0", v->name,
                            value), -1;
        }
    }
    /* before initialisation the parameters may still be mid-edit; a
     * terminated instance may never have been initialised */
    if (!(s->mode & M_RUNNING)) return 0;
    if (dea_model_build(&s->params, m, msg, len) != 0) return -1;
    const DeaTrajectory *tr = &s->last_traj;
    if (!(isfinite(tr->t0) && isfinite(tr->x0) && isfinite(tr->v0) && isfinite(tr->a0) && isfinite(tr->V_B)))
        return snprintf(msg, len, "its last trajectory is not finite"), -1;
    if (!isfinite(s->charge_ref.V_B))
        return snprintf(msg, len, "the voltage its charge refers to, %g V, is not finite", s->charge_ref.V_B), -1;
    if (dea_position_check(m, s->charge_ref.x, "the position its charge refers to", msg, len) != 0) return -1;
    (void)c;
    return 0;
}

/* Installs a validated state: after a state is taken or restored the next
 * step restarts the solver, so that the run going on from the snapshot and a
 * run restored from it are identical bit for bit (CVODE's internal history
 * cannot be saved). */
static fmi2Status install_state(Instance *c, const char *fn, const DynState *s)
{
    DeaModel m;
    if (validate_state(c, s, &m, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the state is refused: %s; the instance is unchanged", fn, c->msg);
        return fmi2Error;
    }
    const int running = (s->mode & M_RUNNING) != 0;
    if (running) {
        /* its outputs must be computable: a usable point gives finite outputs */
        const DeaModel saved_model = c->model;
        const int saved_valid = c->model_valid;
        c->model = m;
        DeaOutputs o;
        const OutputPoint pt = output_point(s);
        DeaInputs at = s->inputs;
        at.x = pt.x, at.a = pt.a, at.V_B = pt.V_B;
        if (inputs_usable(c, &at, c->msg, sizeof c->msg) && compute_outputs(c, s, &o, c->msg, sizeof c->msg) != 0) {
            c->model = saved_model;
            c->model_valid = saved_valid;
            LOG_ERR(c, "%s: the state is refused: %s; the instance is unchanged", fn, c->msg);
            return fmi2Error;
        }
    }
    c->s = *s;
    if (running) c->model = m;
    c->model_valid = running;
    c->s.restart_pending = 1;
    c->s.outputs_dirty = 1;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    CHECK_ALLOWED("fmi2GetFMUstate", M_ANY);
    if (!FMUstate) {
        LOG_ERR(c, "fmi2GetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    c->s.restart_pending = 1;
    SavedState *saved = *FMUstate ? (SavedState *)*FMUstate : malloc(sizeof *saved);
    if (!saved) {
        LOG_ERR(c, "fmi2GetFMUstate: out of memory");
        return fmi2Error;
    }
    if (*FMUstate && saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "fmi2GetFMUstate: *FMUstate is not a state of this FMU");
        return fmi2Error;
    }
    saved->magic = STATE_MAGIC;
    memcpy(&saved->s, &c->s, sizeof c->s);
    *FMUstate = saved;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate)
{
    CHECK_ALLOWED("fmi2SetFMUstate", M_ANY);
    const SavedState *saved = FMUstate;
    if (!saved || saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU");
        return fmi2Error;
    }
    return install_state(c, "fmi2SetFMUstate", &saved->s);
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    CHECK_ALLOWED("fmi2FreeFMUstate", M_ANY);
    if (!FMUstate || !*FMUstate) return fmi2OK;
    SavedState *saved = *FMUstate;
    if (saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "fmi2FreeFMUstate: FMUstate is not a state of this FMU");
        return fmi2Error;
    }
    saved->magic = 0;
    free(saved);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Blob: header (magic, format, payload size, GUID hash, checksum), DynState. */
typedef struct {
    uint32_t magic, format;
    uint64_t payload_size, guid_hash, checksum;
} BlobHeader;

static uint64_t fnv1a(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

#define BLOB_SIZE (sizeof(BlobHeader) + sizeof(DynState))

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate,
                                                  size_t *size)
{
    CHECK_ALLOWED("fmi2SerializedFMUstateSize", M_ANY);
    const SavedState *saved = FMUstate;
    if (!saved || saved->magic != STATE_MAGIC || !size) {
        LOG_ERR(c, "fmi2SerializedFMUstateSize: FMUstate is not a state of this FMU, or size is NULL");
        return fmi2Error;
    }
    *size = BLOB_SIZE;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size)
{
    CHECK_ALLOWED("fmi2SerializeFMUstate", M_ANY);
    const SavedState *saved = FMUstate;
    if (!saved || saved->magic != STATE_MAGIC || !serializedState) {
        LOG_ERR(c, "fmi2SerializeFMUstate: FMUstate is not a state of this FMU, or the buffer is NULL");
        return fmi2Error;
    }
    if (size < BLOB_SIZE) {
        LOG_ERR(c, "fmi2SerializeFMUstate: buffer of %zu bytes is too small: %zu needed", size,
                (size_t)BLOB_SIZE);
        return fmi2Error;
    }
    BlobHeader hdr = {BLOB_MAGIC, BLOB_FORMAT, sizeof(DynState), fnv1a(DEA_GUID, strlen(DEA_GUID)),
                      fnv1a(&saved->s, sizeof saved->s)};
    memcpy(serializedState, &hdr, sizeof hdr);
    memcpy(serializedState + sizeof hdr, &saved->s, sizeof saved->s);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component component,
                                               const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate)
{
    CHECK_ALLOWED("fmi2DeSerializeFMUstate", M_ANY);
    if (!serializedState || !FMUstate) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
        return fmi2Error;
    }
    BlobHeader hdr;
    if (size < sizeof hdr) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: blob of %zu bytes is truncated: %zu expected", size,
                (size_t)BLOB_SIZE);
        return fmi2Error;
    }
    memcpy(&hdr, serializedState, sizeof hdr);
    if (hdr.magic != BLOB_MAGIC) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: not a ConstantForceDEA state blob (bad magic)");
        return fmi2Error;
    }
    if (hdr.format != BLOB_FORMAT || hdr.guid_hash != fnv1a(DEA_GUID, strlen(DEA_GUID))) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: blob comes from another version of the FMU (format %u, "
                   "expected %u with GUID %s)",
                (unsigned)hdr.format, BLOB_FORMAT, DEA_GUID);
        return fmi2Error;
    }
    if (hdr.payload_size != sizeof(DynState) || size != BLOB_SIZE) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: blob of %zu bytes has the wrong size: %zu expected", size,
                (size_t)BLOB_SIZE);
        return fmi2Error;
    }
    DynState s;
    memcpy(&s, serializedState + sizeof hdr, sizeof s);
    if (fnv1a(&s, sizeof s) != hdr.checksum) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: blob is damaged (checksum mismatch)");
        return fmi2Error;
    }
    DeaModel m;
    if (validate_state(c, &s, &m, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: the blob's state is refused: %s", c->msg);
        return fmi2Error;
    }
    SavedState *saved = *FMUstate ? (SavedState *)*FMUstate : malloc(sizeof *saved);
    if (!saved) {
        LOG_ERR(c, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    saved->magic = STATE_MAGIC;
    saved->s = s;
    *FMUstate = saved;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component component,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[])
{
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown,
        (void)dvUnknown;
    CHECK_ALLOWED("fmi2GetDirectionalDerivative", M_ANY);
    LOG_ERR(c, "fmi2GetDirectionalDerivative: providesDirectionalDerivative is false");
    return fmi2Error;
}

/* ---- Model Exchange functions: exported, refused --------------------- */

#define ME_ONLY(fn)                                                                        \
    do {                                                                                   \
        Instance *c = (Instance *)component;                                               \
        if (c) LOG_ERR(c, "%s belongs to Model Exchange; this FMU is Co-Simulation only", fn); \
        return fmi2Error;                                                                  \
    } while (0)

FMI2_Export fmi2Status fmi2EnterEventMode(fmi2Component component) { ME_ONLY("fmi2EnterEventMode"); }

FMI2_Export fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info)
{
    (void)info;
    ME_ONLY("fmi2NewDiscreteStates");
}

FMI2_Export fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component)
{
    ME_ONLY("fmi2EnterContinuousTimeMode");
}

FMI2_Export fmi2Status fmi2CompletedIntegratorStep(fmi2Component component,
                                                   fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi2Boolean *enterEventMode,
                                                   fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    ME_ONLY("fmi2CompletedIntegratorStep");
}

FMI2_Export fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time)
{
    (void)time;
    ME_ONLY("fmi2SetTime");
}

FMI2_Export fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx)
{
    (void)x, (void)nx;
    ME_ONLY("fmi2SetContinuousStates");
}

FMI2_Export fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx)
{
    (void)derivatives, (void)nx;
    ME_ONLY("fmi2GetDerivatives");
}

FMI2_Export fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[],
                                              size_t ni)
{
    (void)eventIndicators, (void)ni;
    ME_ONLY("fmi2GetEventIndicators");
}

FMI2_Export fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx)
{
    (void)x, (void)nx;
    ME_ONLY("fmi2GetContinuousStates");
}

FMI2_Export fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component,
                                                         fmi2Real x_nominal[], size_t nx)
{
    (void)x_nominal, (void)nx;
    ME_ONLY("fmi2GetNominalsOfContinuousStates");
}
