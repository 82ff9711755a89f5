/* The version-neutral instance core (instance.h), on one model binding
 * (model_api.h).  Shape (after the Modelica Reference-FMUs' split of the
 * instance from its FMI 2 / FMI 3 functions, with CVODE instead of their
 * Euler steps): the shims check their standard's call-state masks and call
 * in here; every value rule, the stepping policy and the state format are
 * here, once for every interface.
 *
 * The dynamic state that an FMU state saves and the serialized blob holds is
 * DynState: plain data, no pointers. */
#include "instance.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>





#include "model_api.h"
#include "solver.h"
#include "text.h"

#define LOG_NAME(id, name, description) name,
const char *const INST_LOG_CATEGORY_NAMES[INST_N_LOG_CATEGORIES] = {INST_LOG_CATEGORIES(LOG_NAME)};

static const VarInfo VAR_TABLE[] = {MODEL_VARIABLES(VAR_INFO)};
#define NVARS (sizeof VAR_TABLE / sizeof VAR_TABLE[0])

/* ---- the state ---------------------------------------------------------- */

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

/* ---- logging -------------------------------------------------------------- */

static void log_message(Instance *c, InstStatus status, int category, const char *fmt, ...) INST_PRINTF(4, 5);

static void log_message(Instance *c, InstStatus status, int category, const char *fmt, ...)
{
    if (!c || !c->logger) return;
    if (!c->log_enabled[category] && !c->log_enabled[LOG_ALL]) return;
    char text[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    c->logger(c->env, c->name, status, INST_LOG_CATEGORY_NAMES[category], text);
}

#define LOG_ERR(c, ...) log_message((c), INST_ERROR, LOG_ERROR, __VA_ARGS__)
#define LOG_DISCARD(c, ...) log_message((c), INST_DISCARD, LOG_DISCARD, __VA_ARGS__)
#define LOG_WARN(c, ...) log_message((c), INST_WARNING, LOG_WARNING, __VA_ARGS__)
#define LOG_EVENT(c, ...) log_message((c), INST_OK, LOG_EVENTS, __VA_ARGS__)

void inst_log_error(Instance *c, const char *fmt, ...)
{
    if (!c || !c->logger || (!c->log_enabled[LOG_ERROR] && !c->log_enabled[LOG_ALL])) return;
    char text[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    c->logger(c->env, c->name, INST_ERROR, INST_LOG_CATEGORY_NAMES[LOG_ERROR], text);
}

InstMode inst_mode(const Instance *c) { return (InstMode)c->s.mode; }

int inst_allowed(Instance *c, const char *fn, InstAllowed a, const char *where, const char *(*mode_text)(InstMode))
{
    if (!c) return 0;
    const int cs = c->s.kind == KIND_CO_SIMULATION;
    if (!(a.interfaces & (cs ? INST_CS : INST_ME))) {
        inst_log_error(c, "%s belongs to %s; this instance was instantiated for %s only", fn,
                       cs ? "Model Exchange" : "Co-Simulation", cs ? "Co-Simulation" : "Model Exchange");
        return 0;
    }
    if (c->s.mode & a.modes) return 1;
    inst_log_error(c, "%s is not allowed in %s '%s'", fn, where, mode_text((InstMode)c->s.mode));
    return 0;
}
InstKind inst_kind(const Instance *c) { return (InstKind)c->s.kind; }

/* ---- variables -------------------------------------------------------------- */

static const VarInfo *find_var(unsigned vr)
{
    size_t lo = 0, hi = NVARS; /* the table is sorted by value reference */
    while (lo < hi) {
        const size_t mid = (lo + hi) / 2;
        if (VAR_TABLE[mid].vr == vr) return &VAR_TABLE[mid];
        if (VAR_TABLE[mid].vr < vr) lo = mid + 1;
        else hi = mid;
    }
    return NULL;
}

/* Where a stored variable lives in a state (NULL for the computed locals). */
static char *var_address(DynState *s, const VarInfo *v)
{
    switch (v->group) {
    case VG_MODEL:
        if (v->causality == VC_INPUT) return (char *)&s->inputs + v->offset;
        if (v->causality == VC_OUTPUT) return (char *)&s->outputs + v->offset;
        return (char *)&s->params + v->offset;
    case VG_SOLVER: return (char *)&s->solver + v->offset;
    case VG_COUNTER: return (char *)&s->counters + v->offset;
    default: return NULL;
    }
}

static double stored_value(DynState *s, const VarInfo *v)
{
    const char *a = var_address(s, v);
    return v->type == VT_REAL ? *(const double *)a : (double)*(const int *)a;
}

static const char *type_name(VarType t) { return t == VT_REAL ? "Real" : t == VT_INTEGER ? "Integer" : "Boolean"; }

static const VarInfo *lookup(Instance *c, const char *fn, unsigned vr, VarType type)
{
    const VarInfo *v = find_var(vr);
    if (!v) {
        LOG_ERR(c, "%s: unknown value reference %u", fn, vr);
        return NULL;
    }
    if (v->type != type) {
        LOG_ERR(c, "%s: value reference %u (%s) is a %s, not a %s", fn, vr, v->name, type_name(v->type), type_name(type));
        return NULL;
    }
    return v;
}

InstStatus inst_no_such_variables(Instance *c, const char *fn, const char *type, const unsigned vr[], size_t n)
{
    if (n == 0) return INST_OK;
    const VarInfo *v = find_var(vr[0]);
    if (v)
        LOG_ERR(c, "%s: value reference %u (%s) is a %s, not a %s (this FMU has no %s variables)", fn, vr[0], v->name,
                type_name(v->type), type, type);
    else LOG_ERR(c, "%s: unknown value reference %u (this FMU has no %s variables)", fn, vr[0], type);
    return INST_ERROR;
}

/* ---- defaults, model and solver ------------------------------------------------ */

static void set_defaults(DynState *s, InstKind kind)
{
    memset(s, 0, sizeof *s);
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VAR_TABLE[i];
        if (v->causality == VC_OUTPUT || v->causality == VC_LOCAL) continue;
        char *a = var_address(s, v);
        if (v->type == VT_REAL) *(double *)a = v->start;
        else *(int *)a = (int)v->start;
    }
    s->mode = MODE_INSTANTIATED;
    s->kind = kind;
    s->rtol = MODEL_DEFAULT_TOLERANCE;
    s->outputs_dirty = 1;
    s->restart_pending = 1;
    s->t_evaluated = -INFINITY;
}

/* Every parameter in its range (the table), then the model built from
 * them (what holds together). */
static int build_model(const DynState *s, Model *m, char *msg, size_t len)
{
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VAR_TABLE[i];
        if (v->causality != VC_PARAMETER) continue;
        if (var_range_check(v->range, v->name, stored_value((DynState *)s, v), msg, len) != 0) return -1;
    }
    return model_build(&s->params, m, msg, len);
}

static InstStatus ensure_model(Instance *c, const char *fn)
{
    if (c->model_valid) return INST_OK;
    if (build_model(&c->s, &c->model, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
        return INST_ERROR;
    }
    c->model_valid = 1;
    return INST_OK;
}

static SolverLimits solver_limits(const SolverParams *p) { return *p; }

/* The solver's callbacks: the trajectory of the step being integrated. */
typedef struct StepContext {
    const Model *model;
    ModelTrajectory traj;
    ModelReference ref; /* what the solver's state refers to */
    int watch_early;    /* the early-return roots are watched (FMI 3, earlyReturnAllowed) */
} StepContext;

static int cb_rhs(double t, const double *y, double *ydot, void *user)
{
    const StepContext *k = user;
    model_rhs_solved(k->model, &k->traj, t, &k->ref, y, ydot);
    return 0;
}
static void cb_jacobian(double t, const double *y, double *J, void *user)
{
    const StepContext *k = user;
    model_jacobian_solved(k->model, &k->traj, t, &k->ref, y, J);
}
static void cb_quadratures(double t, const double *y, double *rates, void *user)
{
    const StepContext *k = user;
    model_quadrature_rates(k->model, &k->traj, t, &k->ref, y, rates);
}
static void cb_roots(double t, const double *y, double *g, void *user)
{
    const StepContext *k = user;
    model_roots(k->model, &k->traj, t, &k->ref, y, g);
    /* an early-return root not asked for never crosses */
    if (!k->watch_early)
        for (int i = MODEL_NEVENT_ROOTS; i < MODEL_NROOTS; ++i) g[i] = 1.0;
}


/* ---- life cycle ------------------------------------------------------------------ */

Instance *inst_new(InstKind kind, const char *name, const char *token, InstLogger logger, const void *env,
                   size_t env_size, int logging_on, int early_return_allowed, const char *function)
{
    name = name ? name : "";
    if (!token || strcmp(token, INST_TOKEN) != 0) {
        char text[512];
        snprintf(text, sizeof text, "%s: %s '%.100s' does not match this binary's '%s'", function,
                 strncmp(function, "fmi2", 4) == 0 ? "GUID" : "instantiationToken", token ? token : "(NULL)", INST_TOKEN);
        if (logger) logger((void *)env, name, INST_ERROR, "logStatusError", text);
        return NULL;
    }
    Instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->name = malloc(strlen(name) + 1);
    StepContext *ctx = malloc(sizeof *ctx);
    void *env_copy = env_size ? malloc(env_size) : NULL;
    if (!c->name || !ctx || (env_size && !env_copy)) {
        free(env_copy);
        free(ctx);
        free(c->name);
        free(c);
        return NULL;
    }
    strcpy(c->name, name);
    if (env_size) memcpy(env_copy, env, env_size);
    c->env = env_copy;
    c->logger = logger;
    c->early_return_allowed = early_return_allowed != 0;
    c->log_enabled[LOG_WARNING] = c->log_enabled[LOG_DISCARD] = c->log_enabled[LOG_ERROR] = 1;
    if (logging_on) c->log_enabled[LOG_EVENTS] = 1;
    set_defaults(&c->s, kind);
    ctx->model = &c->model;
    ctx->watch_early = c->early_return_allowed;
    const SolverProblem problem = {MODEL_NSOLVED, MODEL_NSTATES - MODEL_NSOLVED, MODEL_NROOTS, cb_rhs,
                                   cb_jacobian,   cb_quadratures,                cb_roots,     ctx};
    c->ctx = ctx;
    if (kind == KIND_CO_SIMULATION) {
        c->solver = solver_create(&problem, c->msg, sizeof c->msg);
        if (!c->solver) {
            LOG_ERR(c, "%s: %s", function, c->msg);
            inst_free(c);
            return NULL;
        }
    }
    return c;
}

void inst_free(Instance *c)
{
    if (!c) return;
    solver_free(c->solver);
    free(c->ctx);
    free(c->env);
    free(c->name);
    free(c);
}

InstStatus inst_set_debug_logging(Instance *c, const char *fn, int on, size_t n, const char *const categories[])
{
    if (n == 0) {
        for (int k = 0; k < INST_N_LOG_CATEGORIES; ++k) c->log_enabled[k] = on ? 1 : 0;
        return INST_OK;
    }
    for (size_t i = 0; i < n; ++i) {
        int k = 0;
        while (k < INST_N_LOG_CATEGORIES && !(categories[i] && strcmp(categories[i], INST_LOG_CATEGORY_NAMES[k]) == 0)) ++k;
        if (k == INST_N_LOG_CATEGORIES) {
            LOG_ERR(c, "%s: unknown log category '%s'", fn, categories[i] ? categories[i] : "(NULL)");
            return INST_ERROR;
        }
        c->log_enabled[k] = on ? 1 : 0;
    }
    return INST_OK;
}

InstStatus inst_setup(Instance *c, const char *fn, int tolerance_defined, double tolerance, double start,
                      int stop_defined, double stop)
{
    if (tolerance_defined && !(tolerance >= 1e-14 && tolerance <= 0.1)) {
        LOG_ERR(c, "%s: tolerance = %g is out of range: allowed range is [1e-14, 0.1]", fn, tolerance);
        return INST_ERROR;
    }
    if (!isfinite(start)) {
        LOG_ERR(c, "%s: startTime = %g is not finite", fn, start);
        return INST_ERROR;
    }
    if (stop_defined && !(stop >= start)) {
        LOG_ERR(c, "%s: stopTime = %g is out of range: allowed range is [startTime = %g, inf)", fn, stop, start);
        return INST_ERROR;
    }
    c->s.rtol = tolerance_defined ? tolerance : MODEL_DEFAULT_TOLERANCE;
    c->s.start_time = c->s.time = start;
    c->s.stop_time_defined = stop_defined ? 1 : 0;
    c->s.stop_time = stop;
    return INST_OK;
}

InstStatus inst_enter_init(Instance *c)
{
    c->s.mode = MODE_INIT;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

/* ---- outputs ---------------------------------------------------------------------- */

/* The trajectory and the instant the outputs of a state are evaluated at. */
static ModelTrajectory output_trajectory(const DynState *s, double *t)
{
    if (s->kind == KIND_MODEL_EXCHANGE && (s->mode & MODE_RUNNING)) {
        *t = s->time;
        return s->traj;
    }
    if ((s->mode & MODE_CS_RUNNING) && s->tau_out > 0.0) {
        *t = s->traj.t0 + s->tau_out;
        return s->traj;
    }
    *t = 0.0;
    return (ModelTrajectory){0.0, s->inputs};
}

/* Model Exchange's state is the physical state (model_physical_reference):
 * it depends on no input, so inputs set at any instant are used as they are
 * and nothing is ever re-expressed; the reference only follows the inputs
 * (the position the capacitance is evaluated at). */
static void me_view(const DynState *s, double y[MODEL_NSTATES], ModelReference *ref)
{
    const ModelInputs now = model_inputs_at(&s->traj, s->time);
    memcpy(y, s->y, sizeof s->y);
    *ref = s->ref;
    model_reference_follow(ref, &now);
}

/* The initial state at the inputs, as the interface holds it: Model
 * Exchange's in its physical form. */
static void initial_state(const Model *m, int kind, const ModelInputs *in, double y[MODEL_NSTATES],
                          ModelReference *ref)
{
    model_initial_state(m, in, y, ref);
    if (kind == KIND_MODEL_EXCHANGE) {
        const ModelReference physical = model_physical_reference(ref);
        model_rebase(m, y, ref, &physical);
        *ref = physical;
        model_reference_follow(ref, in);
    }
}

/* Every field of ModelOutputs is a Real output of the model, so that the
 * finite check can scan the struct without the table. */
#define COUNT_REAL_OUTPUT(vr, name, type, caus, ...) \
    +(VAR_TYPE_##type == VT_REAL && VAR_CAUS_##caus == VC_OUTPUT ? 1 : 0)
_Static_assert(sizeof(ModelOutputs) == sizeof(double) * (0 MODEL_VARIABLES(COUNT_REAL_OUTPUT)),
               "ModelOutputs must hold the model's Real outputs and nothing else");

/* Every Real output finite, or -1 with a message that names the first one
 * that is not and where.  x * 0 is 0 for a finite x and NaN otherwise: one
 * multiply-add per output decides, the table is walked only to word the
 * message. */
static int outputs_finite(const ModelOutputs *o, const ModelInputs *at, char *msg, size_t len)
{
    double values[sizeof(ModelOutputs) / sizeof(double)];
    memcpy(values, o, sizeof values);
    double zero_if_finite = 0.0;
    for (size_t i = 0; i < sizeof values / sizeof values[0]; ++i) zero_if_finite += values[i] * 0.0;
    if (zero_if_finite == 0.0) return 0;
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VAR_TABLE[i];
        if (v->causality != VC_OUTPUT || v->group != VG_MODEL || v->type != VT_REAL) continue;
        const double value = *(const double *)((const char *)o + v->offset);
        if (isfinite(value)) continue;
        char where[256] = "";
        size_t k = 0;
        for (size_t j = 0; j < NVARS && k + 48 < sizeof where; ++j) {
            const VarInfo *in = &VAR_TABLE[j];
            if (in->causality != VC_INPUT || in->type != VT_REAL) continue;
            k += (size_t)snprintf(where + k, sizeof where - k, "%s%s = %s %s", k ? ", " : "", in->name,
                                  TXT_NUM(*(const double *)((const char *)at + in->offset)), in->unit);
        }
        snprintf(msg, len, "output %s = %g is not finite at %s: the computation overflows there, outside the model's "
                 "domain", v->name, value, where);
        return -1;
    }
    return 0;
}

/* The outputs of state s (its mode, inputs, state and trajectory), with the
 * model already built; before initialisation they show the initial state at
 * the inputs.  Returns 0, or -1 with msg (inputs outside the domain, or an
 * output that would not be finite).  inputs_checked: the caller has checked
 * the inputs at the point already (a step checks its whole interval). */
static int compute_outputs_checked(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters,
                                   int inputs_checked, char *msg, size_t len)
{
    double t;
    const ModelTrajectory tr = output_trajectory(s, &t);
    /* the inputs at the point, V_B as set (a new voltage does not move the
     * platform), the velocity as set (it only has to be finite) */
    ModelInputs at = model_inputs_at(&tr, t);
    model_inputs_as_set(&at, &s->inputs);
    if (!inputs_checked && model_check_inputs(&c->model, &at, msg, len) != 0) return -1;
    double y0[MODEL_NSTATES];
    const double *y = s->y;
    ModelReference ref = s->ref;
    ModelOutputs o = s->outputs;
    if (s->mode & (MODE_INSTANTIATED | MODE_INIT)) {
        initial_state(&c->model, s->kind, &s->inputs, y0, &ref);
        y = y0;
    } else if (s->kind == KIND_MODEL_EXCHANGE) {
        me_view(s, y0, &ref);
        y = y0;
    }
    model_outputs(&c->model, &tr, t, &s->inputs, &ref, y, &o);
    if (outputs_finite(&o, &at, msg, len) != 0) return -1;
    *out = o;
    if (c->solver) {
        const SolverStats st = solver_stats(c->solver);
        *counters = (SolverCounters){(int)st.steps, (int)st.rhs_evals, (int)st.jac_evals, (int)st.restarts};
    }
    return 0;
}

static int compute_outputs(Instance *c, const DynState *s, ModelOutputs *out, SolverCounters *counters, char *msg,
                           size_t len)
{
    return compute_outputs_checked(c, s, out, counters, 0, msg, len);
}

/* Brings the outputs up to date.  Returns INST_OK, or INST_ERROR (bad
 * parameters) or INST_WARNING (inputs outside the domain, or outputs that
 * would not be finite: the outputs keep their last values rather than turn
 * NaN, and the message says why). */
static void me_settle_inputs(DynState *s);

static InstStatus update_outputs(Instance *c, const char *fn)
{
    me_settle_inputs(&c->s);
    if (!c->s.outputs_dirty) return INST_OK;
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    if (compute_outputs(c, &c->s, &c->s.outputs, &c->s.counters, c->msg, sizeof c->msg) != 0) {
        if (!c->s.stale_warned) LOG_WARN(c, "%s: outputs not updated: %s", fn, c->msg);
        c->s.stale_warned = 1;
        return INST_WARNING;
    }
    c->s.outputs_dirty = 0;
    return INST_OK;
}

static void warn_sink(void *ctx, const char *text)
{
    Instance *c = ctx;
    LOG_WARN(c, "%s", text);
}

/* One warning per crossing of the model's limits (breakdown, lost tension). */
static InstStatus check_warnings(Instance *c, double t)
{
    return model_warnings(&c->model, &c->s.outputs, &c->s.warn_flags, t, warn_sink, c) ? INST_WARNING : INST_OK;
}

/* ---- initialisation, termination, reset ------------------------------------------ */

InstStatus inst_exit_init(Instance *c, const char *fn)
{
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    if (model_check_inputs(&c->model, &c->s.inputs, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: initial %s", fn, c->msg);
        return INST_ERROR;
    }
    /* the initial state is built aside and taken only if every output is
     * finite: otherwise the instance stays in initialisation, fixable */
    DynState next = c->s;
    initial_state(&c->model, next.kind, &next.inputs, next.y, &next.ref);
    next.time = next.last_successful_time = next.start_time;
    next.tau_out = 0.0;
    next.traj = (ModelTrajectory){next.start_time, next.inputs};
    next.restart_pending = 1;
    next.mode = next.kind == KIND_CO_SIMULATION ? MODE_STEP_COMPLETE : MODE_EVENT;
    if (compute_outputs(c, &next, &next.outputs, &next.counters, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the initial state is refused: %s", fn, c->msg);
        return INST_ERROR;
    }
    next.outputs_dirty = 0;
    c->s = next;
    return check_warnings(c, c->s.time);
}

InstStatus inst_terminate(Instance *c)
{
    c->s.mode = MODE_TERMINATED;
    return INST_OK;
}

InstStatus inst_reset(Instance *c)
{
    set_defaults(&c->s, (InstKind)c->s.kind);
    c->model_valid = 0;
    if (c->solver) solver_clear_stats(c->solver);
    return INST_OK;
}

/* The FMU's clock: a multiple of 2^(e - 40) where 2^e is the time's
 * magnitude (at least 1 s). */
static double clock_resolution(double t)
{
    /* 2^(e - 40) from the exponent field of max(|t|, 1) itself (this runs
     * several times per step; ldexp and ilogb are library calls) */
    const double m = fabs(t) > 1.0 ? fabs(t) : 1.0;
    uint64_t bits;
    memcpy(&bits, &m, sizeof bits);
    const uint64_t biased = (bits >> 52) & 0x7ff;
    if (biased == 0x7ff) return ldexp(1.0, ilogb(m) - 40); /* not finite: as the library says */
    bits = (biased - 40) << 52;
    double q;
    memcpy(&q, &bits, sizeof q);
    return q;
}

/* ---- getters and setters ----------------------------------------------------------- */

/* The value of a local (a continuous state or its derivative) now. */
static int local_value(Instance *c, const VarInfo *v, double *value)
{
    me_settle_inputs(&c->s);
    double y[MODEL_NSTATES];
    ModelReference ref;
    double t;
    const ModelTrajectory tr = output_trajectory(&c->s, &t);
    if (c->s.mode & (MODE_INSTANTIATED | MODE_INIT)) {
        const ModelInputs at = model_inputs_at(&tr, t);
        if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) != 0) return -1;
        initial_state(&c->model, c->s.kind, &c->s.inputs, y, &ref);
    } else if (c->s.kind == KIND_MODEL_EXCHANGE) {
        me_view(&c->s, y, &ref);
    } else {
        /* Co-Simulation: the solver's state re-expressed at the output point */
        memcpy(y, c->s.y, sizeof y);
        ref = c->s.ref;
        const ModelInputs at = model_inputs_at(&tr, t);
        model_reference_follow(&ref, &at);
        model_rebase(&c->model, y, &c->s.ref, &ref);
    }
    /* the states as the table declares them: physical in every interface */
    const ModelReference physical = model_physical_reference(&ref);
    model_rebase(&c->model, y, &ref, &physical);
    ref = physical;
    if (v->group == VG_STATE) {
        *value = y[v->offset];
    } else if (v->group == VG_INDICATOR) {
        double g[MODEL_NROOTS > 0 ? MODEL_NROOTS : 1];
        model_roots(&c->model, &tr, t, &ref, y, g);
        *value = g[v->offset];
    } else {
        double ydot[MODEL_NSTATES];
        model_rates(&c->model, &tr, t, &ref, y, ydot);
        *value = ydot[v->offset];
    }
    return 0;
}

InstStatus inst_get_real(Instance *c, const char *fn, const unsigned vr[], size_t n, double value[])
{
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] == INST_TIME_VR) { /* the independent variable (FMI 3 declares it) */
            value[i] = c->s.time;
            continue;
        }
        const VarInfo *v = lookup(c, fn, vr[i], VT_REAL);
        if (!v) return INST_ERROR;
        if (v->causality == VC_OUTPUT) {
            const InstStatus s = update_outputs(c, fn);
            if (s == INST_ERROR) return INST_ERROR;
            if (s > status) status = s;
        }
        if (v->causality == VC_LOCAL) {
            if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
            int refused = local_value(c, v, &value[i]) != 0;
            if (!refused && !isfinite(value[i])) {
                /* a rate that overflows at this point: say so, with where */
                snprintf(c->msg, sizeof c->msg, "it would be %g at t = %s s, not finite: the model leaves its "
                         "domain there", value[i], TXT_NUM(c->s.time));
                refused = 1;
            }
            if (refused) {
                LOG_WARN(c, "%s: %s is not available here: %s", fn, v->name, c->msg);
                value[i] = 0.0;
                status = INST_WARNING;
            }
            continue;
        }
        value[i] = *(const double *)var_address(&c->s, v);
        if (!isfinite(value[i])) { /* only an input can be: as the caller set it */
            LOG_WARN(c, "%s: input %s = %g is not finite (as set); a step will refuse it", fn, v->name, value[i]);
            status = INST_WARNING;
        }
    }
    return status;
}

static InstStatus get_int_like(Instance *c, const char *fn, VarType type, const unsigned vr[], size_t n, int value[])
{
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = lookup(c, fn, vr[i], type);
        if (!v) return INST_ERROR;
        if (v->causality == VC_OUTPUT) {
            const InstStatus s = update_outputs(c, fn);
            if (s == INST_ERROR) return INST_ERROR;
            if (s > status) status = s;
        }
        value[i] = *(const int *)var_address(&c->s, v);
    }
    return status;
}

InstStatus inst_get_int(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[])
{
    return get_int_like(c, fn, VT_INTEGER, vr, n, value);
}

InstStatus inst_get_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, int value[])
{
    return get_int_like(c, fn, VT_BOOLEAN, vr, n, value);
}

const char *inst_mode_name(InstMode mode)
{
    switch (mode) {
    case MODE_INSTANTIATED: return "instantiated";
    case MODE_INIT: return "initialization mode";
    case MODE_STEP_COMPLETE: return "step complete";
    case MODE_STEP_FAILED: return "step failed";
    case MODE_EVENT: return "event mode";
    case MODE_CONTINUOUS: return "continuous-time mode";
    case MODE_TERMINATED: return "terminated";
    default: return "unknown";
    }
}

/* Whether a variable may be set now; logs why not. */
static int settable(Instance *c, const char *fn, const VarInfo *v)
{
    if (v->causality == VC_OUTPUT || v->causality == VC_LOCAL) {
        LOG_ERR(c, "%s: %s is %s and cannot be set", fn, v->name,
                v->causality == VC_OUTPUT ? "an output" : "computed by the FMU (a state or a derivative: "
                                                          "fmi2SetContinuousStates sets the states)");
        return 0;
    }
    if (v->causality == VC_PARAMETER && !(c->s.mode & (MODE_INSTANTIATED | MODE_INIT))) {
        LOG_ERR(c, "%s: parameter %s has variability fixed: it can be set only before the initialization mode "
                   "ends (mode is '%s')", fn, v->name, inst_mode_name((InstMode)c->s.mode));
        return 0;
    }
    if (v->causality == VC_INPUT && (c->s.mode & MODE_TERMINATED)) {
        LOG_ERR(c, "%s: input %s cannot be set in mode '%s'", fn, v->name, inst_mode_name((InstMode)c->s.mode));
        return 0;
    }
    return 1;
}

/* Stores one value whose checks have passed. */
static void store(Instance *c, const VarInfo *v, double value)
{
    char *addr = var_address(&c->s, v);
    if (v->type == VT_REAL) *(double *)addr = value;
    else *(int *)addr = (int)value;
    if (v->causality == VC_PARAMETER) c->model_valid = 0;
    c->s.outputs_dirty = 1;
    c->s.stale_warned = 0;
    if (v->causality != VC_INPUT) return;
    const int restarts = model_input_starts_trajectory(v->vr);
    if (c->s.kind == KIND_CO_SIMULATION) {
        /* a new position, velocity or acceleration starts a new trajectory at
         * the current time; a held input (the voltage) does not move it */
        if (restarts) c->s.tau_out = 0.0;
    } else if ((c->s.mode & MODE_RUNNING) && !restarts) {
        /* Model Exchange: a held input takes effect at once, on the same trajectory */
        *(double *)((char *)&c->s.traj.in + v->offset) = value;
    } else {
        /* the inputs' trajectory starts again now */
        c->s.traj = (ModelTrajectory){c->s.time, c->s.inputs};
    }
}

/* Model Exchange, inputs set in continuous time.  A master may set them one
 * at a time (fmusim), so they are judged together, when the model is next
 * evaluated or the time moves (me_settle_inputs), against the trajectory
 * before the first of them was set.  Inputs that continue it up to rounding
 * keep it (and its anchor, as in Co-Simulation).  Inputs that jump are a
 * discontinuity the environment's solver must restart at: a master that
 * sets its inputs as it evaluates, forward in time, needs nothing, but one
 * that applies them only at its communication points (fmpy, fmusim) has by
 * then evaluated the model past this instant with the old inputs: only then
 * the FMU asks for a step event (fmi2CompletedIntegratorStep's
 * enterEventMode), at which such masters restart their solver here.  The
 * states are physical and stay as they are. */
static void me_inputs_set(DynState *s, const ModelTrajectory *before)
{
    if (s->inputs_pending) return;
    s->inputs_pending = 1;
    s->pending_from = *before;
}

static void me_settle_inputs(DynState *s)
{
    if (!s->inputs_pending) return;
    s->inputs_pending = 0;
    if (model_inputs_continue(&s->pending_from, s->time, &s->inputs, clock_resolution(s->time))) {
        s->traj = s->pending_from;
        return;
    }
    if (s->t_evaluated > s->time + clock_resolution(s->time)) s->input_jump = 1;
}

InstStatus inst_set_real(Instance *c, const char *fn, const unsigned vr[], size_t n, const double value[])
{
    const ModelTrajectory before = c->s.traj;
    /* all or nothing: check every entry before storing any; the entries
     * found are kept for the store (a master sets a few inputs per step) */
    enum { KEPT = 16 };
    const VarInfo *found[KEPT];
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = lookup(c, fn, vr[i], VT_REAL);
        if (!v || !settable(c, fn, v)) return INST_ERROR;
        if (v->causality == VC_PARAMETER && var_range_check(v->range, v->name, value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
            return INST_ERROR;
        }
        if (i < KEPT) found[i] = v;
    }
    InstStatus status = INST_OK;
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = i < KEPT ? found[i] : find_var(vr[i]);
        store(c, v, value[i]);
        if (v->causality == VC_INPUT && !isfinite(value[i])) {
            LOG_WARN(c, "%s: input %s = %g is not finite: a step will refuse it", fn, v->name, value[i]);
            status = INST_WARNING;
        }
    }
    if (c->s.kind == KIND_MODEL_EXCHANGE && c->s.mode == MODE_CONTINUOUS) me_inputs_set(&c->s, &before);
    return status;
}

static InstStatus set_int_like(Instance *c, const char *fn, VarType type, const unsigned vr[], size_t n,
                               const int value[])
{
    for (size_t i = 0; i < n; ++i) {
        const VarInfo *v = lookup(c, fn, vr[i], type);
        if (!v || !settable(c, fn, v)) return INST_ERROR;
        if (var_range_check(v->range, v->name, (double)value[i], c->msg, sizeof c->msg) != 0) {
            LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
            return INST_ERROR;
        }
    }
    for (size_t i = 0; i < n; ++i) store(c, find_var(vr[i]), (double)value[i]);
    return INST_OK;
}

InstStatus inst_set_int(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[])
{
    return set_int_like(c, fn, VT_INTEGER, vr, n, value);
}

InstStatus inst_set_bool(Instance *c, const char *fn, const unsigned vr[], size_t n, const int value[])
{
    return set_int_like(c, fn, VT_BOOLEAN, vr, n, value);
}

/* ---- Co-Simulation step --------------------------------------------------------------- */

/* t on the FMU's clock: rounded to its resolution there (clock_resolution). */
static double clock_tick(double t)
{
    const double q = clock_resolution(t);
    return rint(t / q) * q;
}

/* Whether the new step's inputs continue the last step's trajectory, so that
 * the solver's history stays valid (no restart).  Every input is treated
 * alike (model_inputs_continue: up to rounding, and for a moving position up
 * to what it moves in one tick of the clock).  A step that continues follows
 * the last trajectory from its own anchor: the solver sees the same
 * polynomial whichever master drives it, and nothing accumulates from step
 * to step.  Anything more is a jump, in a as much as in x or V_B: the BDF
 * history of the last trajectory does not describe the new one (a jump in a
 * breaks the smoothness of dC/dt in eq. 4, and the error test on the charge
 * deficit, whose absolute tolerance resolves the current of the slowest
 * stroke, then fails step after step from an order-5 history), so the
 * solver restarts. */
static int continue_last_step(const DynState *s, double clock_start)
{
    return model_inputs_continue(&s->traj, clock_start, &s->inputs, clock_resolution(clock_start));
}

/* Whether the solver watches root functions at all: the model's events
 * always, the early returns when allowed. */
static int watches_roots(const Instance *c) { return c->early_return_allowed || MODEL_NEVENT_ROOTS > 0; }

/* How far past the step's end the solver may integrate on this step's
 * trajectory, so that a step ending inside one of its internal steps costs
 * an interpolation instead of a stop and restart of the step there.  The
 * trajectory's continuation past clock_end is what the next step's inputs
 * are tested against (continue_last_step): a step that continues it
 * finds the solver's history valid, and one that does not restarts at its
 * start from the interpolated state, so nothing computed past the end on
 * a trajectory that the next step contradicts is ever used.  The horizon
 * reaches ten of CVODE's next internal steps (its largest growth per step)
 * and at least one more step of the same length, where the trajectory stays
 * inside the model's domain; otherwise the step ends exactly at
 * clock_end.  Not limited by stopTime: the results must not depend on
 * whether a master declares one (nothing past it is ever reported).  Only
 * asked when the solver has to step. */
static double lookahead_horizon(Instance *c, const ModelTrajectory *tr, double clock_start, double clock_end)
{
    if (solver_time(c->solver) >= clock_end) return clock_end; /* no internal step needed */
    const double horizon = clock_end + fmax(clock_end - clock_start, 10.0 * solver_next_step(c->solver));
    char msg[8];
    if (!(horizon > clock_end) || model_check_interval(&c->model, tr, clock_end, horizon, msg, sizeof msg) != 0)
        return clock_end;
    return horizon;
}

/* CVODE's relative tolerance in Co-Simulation: a tenth of the FMU's.  A
 * step that ends inside an internal step no longer caps CVODE's steps at
 * the communication step, and with its longer steps the global error per
 * unit of local tolerance grows: measured against tolerance-1e-12 runs on
 * the work cycle and the ramp-hold tests, a tenth keeps the worst output at
 * least as close as stopping at every t+h did (README, Performance), for
 * 2 % more instructions per 1 ms step.
 * Not below 1e-12 unless the FMU's own tolerance is: at 1e-13 CVODE's first
 * step after a kink can fall below the resolution of the time. */
static double solver_tolerance(double rtol) { return fmin(rtol, fmax(0.1 * rtol, 1e-12)); }

/* (Re)starts the solver at t from y, referring to ref. */
static InstStatus restart_solver(Instance *c, const char *fn, double t, const double *y, const ModelReference *ref,
                                 const SolverLimits *lim)
{
    double scale[MODEL_NSTATES];
    const ModelInputs at = model_inputs_at(&c->ctx->traj, t);
    model_scales(&c->model, &at, y, scale);
    c->ctx->ref = *ref;
    if (solver_restart(c->solver, t, y, scale, solver_tolerance(c->s.rtol), lim, watches_roots(c), c->msg,
                       sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: %s", fn, c->msg);
        return INST_ERROR;
    }
    return INST_OK;
}

InstStatus inst_do_step(Instance *c, const char *fn, double t, double h, InstStepResult *result)
{
    DynState *s = &c->s;
    result->early_return = 0;
    result->terminate = 0;
    result->last_successful_time = s->time;
    if (!(isfinite(h) && h > 0.0)) {
        LOG_ERR(c, "%s: communicationStepSize = %g is out of range: allowed range is (0, inf)", fn, h);
        return INST_ERROR;
    }
    if (!(fabs(t - s->time) <= 1e-9 * fmax(1.0, fabs(s->time)))) {
        LOG_ERR(c, "%s: currentCommunicationPoint = %s s is not the FMU's time %s s (the last communication point)", fn,
                TXT_NUM(t), TXT_NUM(s->time));
        return INST_ERROR;
    }
    /* The solver runs on the FMU's clock, which ticks in 2^-40 of the time's
     * magnitude (about a picosecond per second): masters whose communication
     * points differ only by rounding (k*h in integer nanoseconds, start + n*h,
     * a running sum) give CVODE the same times and so get the same results.
     * The master's own times are what the FMU reports. */
    const double t_end = t + h;
    const double clock_start = clock_tick(t), clock_end = clock_tick(t_end);
    if (!(clock_end > clock_start)) {
        LOG_ERR(c, "%s: communicationStepSize = %s s is below the FMU's clock resolution at t = %s s", fn, TXT_NUM(h),
                TXT_NUM(t));
        return INST_ERROR;
    }
    /* a largest internal step below the clock's resolution at the step's
     * end could not advance the time there (bounded work, README) */
    if (s->solver.h_max > 0.0 && s->solver.h_max < clock_resolution(clock_end)) {
        LOG_DISCARD(c, "%s at t = %s s refused: solver.h_max = %s s is below the FMU's clock resolution there, "
                       "2^-40 max(1, |t|) = %s s: internal steps that short cannot advance the time; allowed is 0 "
                       "(no limit) or h_max >= %s s up to this step's end",
                    fn, TXT_NUM(s->time), TXT_NUM(s->solver.h_max), TXT_NUM(clock_resolution(clock_end)),
                    TXT_NUM(clock_resolution(clock_end)));
        s->mode = MODE_STEP_FAILED;
        return INST_DISCARD;
    }
    if (s->stop_time_defined && t_end > s->stop_time + 1e-9 * fmax(1.0, fabs(s->stop_time))) {
        LOG_DISCARD(c, "%s: the step to t = %s s goes past stopTime = %s s", fn, TXT_NUM(t_end), TXT_NUM(s->stop_time));
        s->terminated = 1;
        s->mode = MODE_STEP_FAILED;
        result->terminate = 1;
        return INST_DISCARD;
    }
    if (model_check_inputs(&c->model, &s->inputs, c->msg, sizeof c->msg) != 0) {
        LOG_DISCARD(c, "%s at t = %s s refused: %s", fn, TXT_NUM(s->time), c->msg);
        s->mode = MODE_STEP_FAILED;
        return INST_DISCARD;
    }
    /* the inputs start a new trajectory here, or continue the last one */
    const int continuous = !s->restart_pending && continue_last_step(s, clock_start);
    const ModelTrajectory tr = continuous ? s->traj : (ModelTrajectory){clock_start, s->inputs};
    if (model_check_interval(&c->model, &tr, clock_start, clock_end, c->msg, sizeof c->msg) != 0) {
        LOG_DISCARD(c, "%s at t = %s s refused: %s", fn, TXT_NUM(s->time), c->msg);
        s->mode = MODE_STEP_FAILED;
        return INST_DISCARD;
    }
    c->ctx->traj = tr;
    const SolverLimits lim = solver_limits(&s->solver);
    if (!continuous) {
        /* the physical state is continuous across a jump of the inputs:
         * re-express it for the new start, and let the model see whether
         * the jump is an event of its own (a contact that ends) */
        const ModelReference start = model_reference_at(&s->ref, &tr.in);
        model_rebase(&c->model, s->y, &s->ref, &start);
        s->ref = start;
        if (model_event(&c->model, &tr, clock_start, s->rtol, s->y, &s->ref))
            LOG_EVENT(c, "t = %s s: an event of the model at the inputs' jump", TXT_NUM(s->time));
        if (restart_solver(c, fn, clock_start, s->y, &s->ref, &lim) != INST_OK) return INST_ERROR;
        LOG_EVENT(c, "t = %s s: solver restarted (inputs discontinuous or state restored)", TXT_NUM(s->time));
        s->restart_pending = 0;
    }
    double y[MODEL_NSTATES];
    memcpy(y, s->y, sizeof y); /* the solver advances a copy: s->y stays for a failed step */
    ModelReference ref = s->ref;
    double t_reached = clock_end;
    int root = -1, events = 0, restart_next = 0;
    /* solver.max_steps bounds the internal steps of the whole doStep, the
     * advances between the model's events together */
    const long steps_at_start = solver_stats(c->solver).steps;
    long budget = lim.max_steps;
    for (;;) {
        t_reached = clock_end;
        root = -1;
        solver_set_step_budget(c->solver, budget);
        const double horizon = lookahead_horizon(c, &tr, clock_start, clock_end);
        if (solver_advance(c->solver, clock_end, horizon, y, &t_reached, &root, c->msg, sizeof c->msg) != 0) {
            /* the FMU stays exactly at the start of the failed step */
            s->restart_pending = 1;
            s->mode = MODE_STEP_FAILED;
            LOG_DISCARD(c, "%s from t = %s s with h = %s s failed: %s; the FMU stays at t = %s s, retry with a "
                           "smaller step or looser solver limits",
                        fn, TXT_NUM(s->time), TXT_NUM(h), c->msg, TXT_NUM(s->time));
            return INST_DISCARD;
        }
        if (!(root >= 0 && root < MODEL_NEVENT_ROOTS)) break;
        /* an event of the model inside the step: the state updated there
         * (an impact, the start or end of a contact) and the solver
         * restarted from it; the step goes on to its end */
        if (++events > INST_MAX_EVENTS_PER_STEP) {
            s->restart_pending = 1;
            s->mode = MODE_STEP_FAILED;
            LOG_DISCARD(c, "%s from t = %s s with h = %s s refused: more than %d events of the model within the step "
                           "(t = %s s, %s): the FMU stays at t = %s s",
                        fn, TXT_NUM(s->time), TXT_NUM(h), INST_MAX_EVENTS_PER_STEP,
                        TXT_NUM(t + (t_reached - clock_start)), model_root_name(root), TXT_NUM(s->time));
            return INST_DISCARD;
        }
        const int changed = model_event(&c->model, &tr, t_reached, s->rtol, y, &ref);
        LOG_EVENT(c, "t = %s s: %s%s", TXT_NUM(t + (t_reached - clock_start)), model_root_name(root),
                  changed ? "" : " (no change)");
        if (t_reached >= clock_end) {
            restart_next = changed; /* at the step's end: the next step starts from the new state */
            break;
        }
        budget = lim.max_steps - (solver_stats(c->solver).steps - steps_at_start);
        if (budget < 1) {
            s->restart_pending = 1;
            s->mode = MODE_STEP_FAILED;
            LOG_DISCARD(c, "%s from t = %s s with h = %s s failed: it needed more than solver.max_steps = %d internal "
                           "steps across %d events of the model; the FMU stays at t = %s s",
                        fn, TXT_NUM(s->time), TXT_NUM(h), lim.max_steps, events, TXT_NUM(s->time));
            return INST_DISCARD;
        }
        if (restart_solver(c, fn, t_reached, y, &ref, &lim) != INST_OK) return INST_ERROR;
    }
    const int early = root >= MODEL_NEVENT_ROOTS && t_reached < clock_end;
    /* the step's end is taken only if the state and every output are finite:
     * an overflow is the model leaving its domain, and the FMU stays at the
     * step's start as for any other refused step */
    DynState next = *s;
    memcpy(next.y, y, sizeof y);
    const ModelInputs at_end = model_inputs_at(&tr, t_reached);
    next.ref = model_reference_at(&ref, &at_end);
    next.restart_pending = restart_next;
    next.time = early ? t + (t_reached - clock_start) : t_end;
    next.last_successful_time = next.time;
    next.traj = tr;
    next.last_h = t_reached - clock_start;
    next.tau_out = t_reached - tr.t0;
    next.mode = MODE_STEP_COMPLETE;
    int bad = -1;
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(y[i]) && bad < 0) bad = i;
    if (bad >= 0) {
        snprintf(c->msg, sizeof c->msg, "the solver state %d = %g is not finite at the step's end", bad, y[bad]);
    } else if (compute_outputs_checked(c, &next, &next.outputs, &next.counters, 1, c->msg, sizeof c->msg) == 0) {
        /* (the inputs at the end were checked with the step's interval) */
        next.outputs_dirty = 0;
        next.stale_warned = 0;
        *s = next;
        if (early) {
            result->early_return = 1;
            LOG_EVENT(c, "t = %s s: early return, %s", TXT_NUM(s->time), model_root_name(root));
        }
        result->last_successful_time = s->time;
        return check_warnings(c, s->time);
    }
    s->restart_pending = 1;
    s->mode = MODE_STEP_FAILED;
    LOG_DISCARD(c, "%s from t = %s s with h = %s s refused: %s; the FMU stays at t = %s s", fn, TXT_NUM(s->time),
                TXT_NUM(h), c->msg, TXT_NUM(s->time));
    return INST_DISCARD;
}

double inst_last_successful_time(const Instance *c) { return c->s.last_successful_time; }
int inst_terminated(const Instance *c) { return c->s.terminated; }

/* ---- Model Exchange ---------------------------------------------------------------------- */

size_t inst_number_of_states(void) { return MODEL_NSTATES; }
size_t inst_number_of_event_indicators(void) { return MODEL_NEVENT_INDICATORS; }

InstStatus inst_set_time(Instance *c, double t)
{
    me_settle_inputs(&c->s);
    c->s.time = t;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

static int check_count(Instance *c, const char *fn, size_t n, size_t expected, const char *what)
{
    if (n == expected) return 1;
    LOG_ERR(c, "%s: %zu %s given, the FMU has %zu", fn, n, what, expected);
    return 0;
}

InstStatus inst_set_states(Instance *c, const char *fn, const double x[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "continuous states")) return INST_ERROR;
    memcpy(c->s.y, x, sizeof c->s.y);
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_get_states(Instance *c, const char *fn, double x[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "continuous states")) return INST_ERROR;
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    ModelReference ref;
    if (c->s.mode & MODE_RUNNING) me_view(&c->s, x, &ref);
    else initial_state(&c->model, c->s.kind, &c->s.inputs, x, &ref);
    return INST_OK;
}

/* The point of Model Exchange now, checked: 0, or -1 with msg. */
static int me_point(Instance *c, double y[MODEL_NSTATES], ModelReference *ref, ModelInputs *at)
{
    *at = model_inputs_at(&c->s.traj, c->s.time);
    if (model_check_inputs(&c->model, at, c->msg, sizeof c->msg) != 0) return -1;
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(c->s.y[i])) {
            snprintf(c->msg, sizeof c->msg, "continuous state %d = %g is not finite", i, c->s.y[i]);
            return -1;
        }
    me_view(&c->s, y, ref);
    return 0;
}

InstStatus inst_get_derivatives(Instance *c, const char *fn, double dx[], size_t n)
{
    me_settle_inputs(&c->s);
    if (!check_count(c, fn, n, MODEL_NSTATES, "derivatives")) return INST_ERROR;
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    double y[MODEL_NSTATES];
    ModelReference ref;
    ModelInputs at;
    if (me_point(c, y, &ref, &at) != 0) {
        LOG_DISCARD(c, "%s at t = %s s: %s", fn, TXT_NUM(c->s.time), c->msg);
        return INST_DISCARD;
    }
    model_rates(&c->model, &c->s.traj, c->s.time, &ref, y, dx);
    if (c->s.mode == MODE_CONTINUOUS) c->s.t_evaluated = fmax(c->s.t_evaluated, c->s.time);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(dx[i])) {
            LOG_DISCARD(c, "%s at t = %s s: the derivative of state %zu = %g is not finite: the model leaves its "
                           "domain there",
                        fn, TXT_NUM(c->s.time), i, dx[i]);
            return INST_DISCARD;
        }
    return INST_OK;
}

InstStatus inst_get_nominals(Instance *c, const char *fn, double nominal[], size_t n)
{
    if (!check_count(c, fn, n, MODEL_NSTATES, "nominals")) return INST_ERROR;
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    /* from the parameters alone: the same in every mode of a run */
    model_nominals(&c->model, nominal);
    return INST_OK;
}

InstStatus inst_get_event_indicators(Instance *c, const char *fn, double z[], size_t n)
{
    me_settle_inputs(&c->s);
    if (!check_count(c, fn, n, MODEL_NEVENT_INDICATORS, "event indicators")) return INST_ERROR;
#if MODEL_NEVENT_INDICATORS > 0
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    double y[MODEL_NSTATES], g[MODEL_NROOTS];
    ModelReference ref;
    ModelInputs at;
    if (c->s.mode & MODE_RUNNING) {
        if (me_point(c, y, &ref, &at) != 0) {
            LOG_DISCARD(c, "%s at t = %s s: %s", fn, TXT_NUM(c->s.time), c->msg);
            return INST_DISCARD;
        }
    } else {
        initial_state(&c->model, c->s.kind, &c->s.inputs, y, &ref);
    }
    /* the event indicators are the model's event roots */
    model_roots(&c->model, &c->s.traj, c->s.time, &ref, y, g);
    for (size_t i = 0; i < n; ++i) {
        z[i] = g[i];
        if (!isfinite(z[i])) {
            LOG_DISCARD(c, "%s at t = %s s: event indicator %zu = %g is not finite", fn, TXT_NUM(c->s.time), i, z[i]);
            return INST_DISCARD;
        }
    }
#else
    (void)z;
#endif
    return INST_OK;
}

InstStatus inst_enter_event_mode(Instance *c)
{
    me_settle_inputs(&c->s);
    /* the environment's solver restarts after the event */
    c->s.t_evaluated = -INFINITY;
    c->s.mode = MODE_EVENT;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_update_discrete(Instance *c, int *states_changed, int *terminate, int *next_time_defined,
                                double *next_time)
{
    *states_changed = 0;
    *terminate = 0;
    *next_time_defined = 0;
    *next_time = 0.0;
    if (ensure_model(c, "update of the discrete states") != INST_OK) return INST_ERROR;
    double y[MODEL_NSTATES];
    ModelReference ref;
    me_view(&c->s, y, &ref);
    /* the model's own event (the environment located an event indicator's
     * crossing, or the inputs jumped): impacts, contacts */
    if (model_event(&c->model, &c->s.traj, c->s.time, c->s.rtol, y, &ref))
        LOG_EVENT(c, "t = %s s: an event of the model", TXT_NUM(c->s.time));
    /* only a change of the values is reported (FMI 2.0.4, 3.2.2: true when
     * nothing changed may loop for ever); after an input jump the values are
     * the same and masters restart at the event itself (fmpy does) */
    *states_changed = memcmp(y, c->s.y, sizeof y) != 0;
    c->s.input_jump = 0;
    memcpy(c->s.y, y, sizeof y);
    c->s.ref = ref;
    c->s.outputs_dirty = 1;
    if (update_outputs(c, "update of the discrete states") != INST_OK) return INST_OK;
    return check_warnings(c, c->s.time);
}

InstStatus inst_enter_continuous(Instance *c)
{
    c->s.t_evaluated = -INFINITY;
    c->s.input_jump = 0;
    c->s.inputs_pending = 0;
    c->s.mode = MODE_CONTINUOUS;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_completed_integrator_step(Instance *c, int *enter_event_mode, int *terminate)
{
    me_settle_inputs(&c->s);
    /* the states are physical and need no event; an input jump after the
     * solver has evaluated past it does (me_inputs_set), as do the model's
     * own events, through its event indicators */
    *enter_event_mode = c->s.input_jump;
    if (*enter_event_mode)
        LOG_EVENT(c, "t = %s s: a step event: the inputs jumped after the solver had evaluated the model past "
                     "this instant",
                  TXT_NUM(c->s.time));
    *terminate = 0;
    c->s.outputs_dirty = 1;
    if (update_outputs(c, "completed integrator step") != INST_OK) return INST_OK;
    return check_warnings(c, c->s.time);
}

/* ---- directional derivatives ---------------------------------------------------------- */

/* The index of an input (in table order) or a state (its derivative's
 * field), or -1. */
static int input_index(const VarInfo *v)
{
    int k = 0;
    for (size_t i = 0; i < NVARS; ++i) {
        if (VAR_TABLE[i].causality != VC_INPUT) continue;
        if (&VAR_TABLE[i] == v) return k;
        ++k;
    }
    return -1;
}

static int state_index(const VarInfo *v)
{
    for (size_t i = 0; i < NVARS; ++i)
        if (VAR_TABLE[i].group == VG_DERIVATIVE && VAR_TABLE[i].der == v->vr) return (int)VAR_TABLE[i].offset;
    return -1;
}

InstStatus inst_directional_derivative(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                                       const unsigned knowns[], size_t n_knowns, const double seed[],
                                       double sensitivity[])
{
    me_settle_inputs(&c->s);
    if (ensure_model(c, fn) != INST_OK) return INST_ERROR;
    const int me = c->s.kind == KIND_MODEL_EXCHANGE;
    /* the point: where the outputs are evaluated, the state as the model
     * sees it there */
    double t;
    const ModelTrajectory tr = output_trajectory(&c->s, &t);
    double y[MODEL_NSTATES];
    ModelReference ref;
    ModelInputs at = model_inputs_at(&tr, t);
    if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the inputs are outside the model's domain: %s", fn, c->msg);
        return INST_ERROR;
    }
    if (c->s.mode & (MODE_INSTANTIATED | MODE_INIT)) {
        initial_state(&c->model, c->s.kind, &c->s.inputs, y, &ref);
    } else if (me) {
        me_view(&c->s, y, &ref);
    } else {
        /* Co-Simulation: the solver's state re-expressed at the point */
        memcpy(y, c->s.y, sizeof y);
        ref = c->s.ref;
        model_reference_follow(&ref, &at);
        model_rebase(&c->model, y, &c->s.ref, &ref);
    }
    ModelOutputPartials dout;
    double J[MODEL_NSTATES][MODEL_NSTATES], Jin[MODEL_NSTATES][MODEL_NINPUTS];
    model_outputs_partials(&c->model, &tr, t, &ref, y, &dout);
    model_rates_partials(&c->model, &tr, t, &ref, y, J, Jin);
    if (!me) model_hold_state(&c->model, &tr, t, &ref, y, &dout);
    for (size_t i = 0; i < n_unknowns; ++i) {
        const VarInfo *u = find_var(unknowns[i]);
        const int is_output = u && u->causality == VC_OUTPUT && u->group == VG_MODEL && u->type == VT_REAL;
        const int is_derivative = u && u->group == VG_DERIVATIVE && me;
        if (!is_output && !is_derivative) {
            LOG_ERR(c, "%s: unknown %u%s%s%s is not an output%s", fn, unknowns[i], u ? " (" : "", u ? u->name : "",
                    u ? ")" : "", me ? " or a state derivative" : " of Co-Simulation");
            return INST_ERROR;
        }
        double sum = 0.0;
        for (size_t j = 0; j < n_knowns; ++j) {
            const VarInfo *k = find_var(knowns[j]);
            const int in = k && k->causality == VC_INPUT ? input_index(k) : -1;
            const int st = k && me ? state_index(k) : -1;
            if (in < 0 && st < 0) {
                LOG_ERR(c, "%s: known %u%s%s%s is not an input%s", fn, knowns[j], k ? " (" : "", k ? k->name : "",
                        k ? ")" : "", me ? " or a continuous state" : " of Co-Simulation");
                return INST_ERROR;
            }
            double d;
            if (is_output) {
                const ModelOutputs *col = in >= 0 ? &dout.by_input[in] : &dout.by_state[st];
                d = *(const double *)((const char *)col + u->offset);
            } else {
                d = in >= 0 ? Jin[u->offset][in] : J[u->offset][st];
            }
            sum += d * seed[j];
        }
        if (!isfinite(sum)) {
            /* never a non-finite value behind OK: the partial overflows here */
            LOG_ERR(c, "%s: d %s = %g is not finite at t = %s s: the model's partials overflow there, outside its "
                       "domain",
                    fn, u->name, sum, TXT_NUM(c->s.time));
            return INST_ERROR;
        }
        sensitivity[i] = sum;
    }
    return INST_OK;
}

/* ---- FMU state ----------------------------------------------------------------------- */

InstStatus inst_get_state(Instance *c, const char *fn, void **state)
{
    me_settle_inputs(&c->s);
    if (!state) {
        LOG_ERR(c, "%s: FMUstate is NULL", fn);
        return INST_ERROR;
    }
    c->s.restart_pending = 1;
    SavedState *saved = *state ? (SavedState *)*state : malloc(sizeof *saved);
    if (!saved) {
        LOG_ERR(c, "%s: out of memory", fn);
        return INST_ERROR;
    }
    if (*state && saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "%s: *FMUstate is not a state of this FMU", fn);
        return INST_ERROR;
    }
    saved->magic = STATE_MAGIC;
    memcpy(&saved->s, &c->s, sizeof c->s);
    *state = saved;
    return INST_OK;
}

static int is_flag(int v) { return v == 0 || v == 1; }

/* Checks the content of a state as setting its values, setting up the
 * experiment, initialising and stepping check them: parameter ranges (and,
 * once initialised, the model built from them), a finite state inside the
 * domain, finite and ordered times, mode and flags in range, finite
 * outputs.  Inputs may be anything a caller could have set (a non-finite
 * one is refused by the next step).  Builds the model into m; returns 0, or
 * -1 with msg. */
static int validate_state(const Instance *c, const DynState *s, Model *m, char *msg, size_t len)
{
    if (!(s->mode & MODE_ANY) || (s->mode & (s->mode - 1)))
        return snprintf(msg, len, "mode %d is not a mode of this FMU", s->mode), -1;
    if (s->kind != c->s.kind)
        return snprintf(msg, len, "it is a %s state, this instance is %s",
                        s->kind == KIND_CO_SIMULATION ? "Co-Simulation" : s->kind == KIND_MODEL_EXCHANGE ? "Model Exchange" : "foreign",
                        c->s.kind == KIND_CO_SIMULATION ? "Co-Simulation" : "Model Exchange"), -1;
    const int cs_modes = MODE_STEP_COMPLETE | MODE_STEP_FAILED, me_modes = MODE_EVENT | MODE_CONTINUOUS;
    if ((s->kind == KIND_CO_SIMULATION && (s->mode & me_modes)) || (s->kind == KIND_MODEL_EXCHANGE && (s->mode & cs_modes)))
        return snprintf(msg, len, "mode '%s' does not belong to its interface", inst_mode_name((InstMode)s->mode)), -1;
    const int flags[] = {s->stop_time_defined, s->outputs_dirty, s->stale_warned, s->restart_pending, s->terminated,
                         s->input_jump, s->inputs_pending};
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; ++i)
        if (!is_flag(flags[i])) return snprintf(msg, len, "flag %zu = %d is neither false nor true", i, flags[i]), -1;
    if (s->warn_flags > 0xffu) return snprintf(msg, len, "its warning flags %u are out of range", s->warn_flags), -1;
    if (!(s->rtol >= 1e-14 && s->rtol <= 0.1))
        return snprintf(msg, len, "tolerance = %g is out of range: allowed range is [1e-14, 0.1]", s->rtol), -1;
    if (!(isfinite(s->start_time) && isfinite(s->time) && isfinite(s->last_successful_time)))
        return snprintf(msg, len, "its times (start %g, now %g, last successful %g s) are not finite", s->start_time,
                        s->time, s->last_successful_time), -1;
    if (s->kind == KIND_CO_SIMULATION &&
        !(s->time >= s->start_time && s->last_successful_time >= s->start_time && s->last_successful_time <= s->time))
        return snprintf(msg, len, "its times are out of order: start %s s, now %s s, last successful %s s",
                        TXT_NUM(s->start_time), TXT_NUM(s->time), TXT_NUM(s->last_successful_time)), -1;
    if (s->stop_time_defined && !(isfinite(s->stop_time) && s->stop_time >= s->start_time))
        return snprintf(msg, len, "stopTime = %g is out of range: allowed range is [startTime = %g, inf)", s->stop_time,
                        s->start_time), -1;
    if (!(s->t_evaluated == -INFINITY || isfinite(s->t_evaluated)))
        return snprintf(msg, len, "its latest evaluation time %g s is neither finite nor -inf", s->t_evaluated), -1;
    if (!(isfinite(s->tau_out) && s->tau_out >= 0.0 && isfinite(s->last_h) && s->last_h >= 0.0))
        return snprintf(msg, len, "its output time %g s or last step %g s is out of range", s->tau_out, s->last_h), -1;
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(s->y[i])) return snprintf(msg, len, "state %d = %g is not finite", i, s->y[i]), -1;
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VAR_TABLE[i];
        if (v->causality == VC_INPUT || v->causality == VC_LOCAL) continue;
        const double value = stored_value((DynState *)s, v);
        if (v->causality == VC_PARAMETER) {
            if (var_range_check(v->range, v->name, value, msg, len) != 0) return -1;
        } else if (!isfinite(value)) {
            return snprintf(msg, len, "output %s = %g is not finite", v->name, value), -1;
        } else if (v->type == VT_INTEGER && value < 0.0) {
            return snprintf(msg, len, "counter %s = %g is out of range: allowed range is integers >= 0", v->name, value), -1;
        }
    }
    /* before initialisation the parameters may still be mid-edit; a
     * terminated instance may never have been initialised */
    if (!(s->mode & MODE_RUNNING)) return 0;
    if (build_model(s, m, msg, len) != 0) return -1;
    if (!isfinite(s->traj.t0)) return snprintf(msg, len, "its trajectory's time is not finite"), -1;
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VAR_TABLE[i];
        if (v->causality == VC_INPUT && v->type == VT_REAL &&
            !isfinite(*(const double *)((const char *)&s->traj.in + v->offset)))
            return snprintf(msg, len, "its trajectory's %s is not finite", v->name), -1;
    }
    /* what the state refers to must be a point of the domain */
    if (model_check_reference(m, &s->ref, msg, len) != 0) return -1;
    return 0;
}

/* Installs a validated state: after a state is taken or restored the next
 * step restarts the solver, so that the run going on from the snapshot and a
 * run restored from it are identical bit for bit (CVODE's internal history
 * cannot be saved). */
static InstStatus install_state(Instance *c, const char *fn, const DynState *s)
{
    Model m;
    if (validate_state(c, s, &m, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the state is refused: %s; the instance is unchanged", fn, c->msg);
        return INST_ERROR;
    }
    const int running = (s->mode & MODE_RUNNING) != 0;
    if (running) {
        /* its outputs must be computable: a usable point gives finite outputs */
        const Model saved_model = c->model;
        const int saved_valid = c->model_valid;
        c->model = m;
        ModelOutputs o;
        SolverCounters k;
        double t;
        const ModelTrajectory tr = output_trajectory(s, &t);
        const ModelInputs at = model_inputs_at(&tr, t);
        if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) == 0 &&
            compute_outputs(c, s, &o, &k, c->msg, sizeof c->msg) != 0) {
            c->model = saved_model;
            c->model_valid = saved_valid;
            LOG_ERR(c, "%s: the state is refused: %s; the instance is unchanged", fn, c->msg);
            return INST_ERROR;
        }
    }
    c->s = *s;
    if (running) c->model = m;
    c->model_valid = running;
    c->s.restart_pending = 1;
    c->s.outputs_dirty = 1;
    return INST_OK;
}

InstStatus inst_set_state(Instance *c, const char *fn, const void *state)
{
    const SavedState *saved = state;
    if (!saved || saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "%s: FMUstate is NULL or not a state of this FMU", fn);
        return INST_ERROR;
    }
    return install_state(c, fn, &saved->s);
}

InstStatus inst_free_state(Instance *c, const char *fn, void **state)
{
    if (!state || !*state) return INST_OK;
    SavedState *saved = *state;
    if (saved->magic != STATE_MAGIC) {
        LOG_ERR(c, "%s: FMUstate is not a state of this FMU", fn);
        return INST_ERROR;
    }
    saved->magic = 0;
    free(saved);
    *state = NULL;
    return INST_OK;
}

/* Blob: header (magic, format, payload size, token hash, checksum), DynState. */
typedef struct {
    uint32_t magic, format;
    uint64_t payload_size, token_hash, checksum;
} BlobHeader;

static uint64_t fnv1a(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

#define BLOB_SIZE (sizeof(BlobHeader) + sizeof(DynState))

InstStatus inst_serialized_size(Instance *c, const char *fn, const void *state, size_t *size)
{
    const SavedState *saved = state;
    if (!saved || saved->magic != STATE_MAGIC || !size) {
        LOG_ERR(c, "%s: FMUstate is not a state of this FMU, or size is NULL", fn);
        return INST_ERROR;
    }
    *size = BLOB_SIZE;
    return INST_OK;
}

InstStatus inst_serialize(Instance *c, const char *fn, const void *state, unsigned char *buffer, size_t size)
{
    const SavedState *saved = state;
    if (!saved || saved->magic != STATE_MAGIC || !buffer) {
        LOG_ERR(c, "%s: FMUstate is not a state of this FMU, or the buffer is NULL", fn);
        return INST_ERROR;
    }
    if (size < BLOB_SIZE) {
        LOG_ERR(c, "%s: buffer of %zu bytes is too small: %zu needed", fn, size, (size_t)BLOB_SIZE);
        return INST_ERROR;
    }
    const BlobHeader hdr = {BLOB_MAGIC, BLOB_FORMAT, sizeof(DynState), fnv1a(INST_TOKEN, strlen(INST_TOKEN)),
                            fnv1a(&saved->s, sizeof saved->s)};
    memcpy(buffer, &hdr, sizeof hdr);
    memcpy(buffer + sizeof hdr, &saved->s, sizeof saved->s);
    return INST_OK;
}

InstStatus inst_deserialize(Instance *c, const char *fn, const unsigned char *buffer, size_t size, void **state)
{
    if (!buffer || !state) {
        LOG_ERR(c, "%s: serializedState or FMUstate is NULL", fn);
        return INST_ERROR;
    }
    BlobHeader hdr;
    if (size < sizeof hdr) {
        LOG_ERR(c, "%s: blob of %zu bytes is truncated: %zu expected", fn, size, (size_t)BLOB_SIZE);
        return INST_ERROR;
    }
    memcpy(&hdr, buffer, sizeof hdr);
    if (hdr.magic != BLOB_MAGIC) {
        LOG_ERR(c, "%s: not a " MODEL_IDENTIFIER " state blob (bad magic)", fn);
        return INST_ERROR;
    }
    if (hdr.format != BLOB_FORMAT || hdr.token_hash != fnv1a(INST_TOKEN, strlen(INST_TOKEN))) {
        LOG_ERR(c, "%s: blob comes from another version of the FMU (format %u, expected %u with token %s)", fn,
                (unsigned)hdr.format, BLOB_FORMAT, INST_TOKEN);
        return INST_ERROR;
    }
    if (hdr.payload_size != sizeof(DynState) || size != BLOB_SIZE) {
        LOG_ERR(c, "%s: blob of %zu bytes has the wrong size: %zu expected", fn, size, (size_t)BLOB_SIZE);
        return INST_ERROR;
    }
    DynState s;
    memcpy(&s, buffer + sizeof hdr, sizeof s);
    if (fnv1a(&s, sizeof s) != hdr.checksum) {
        LOG_ERR(c, "%s: blob is damaged (checksum mismatch)", fn);
        return INST_ERROR;
    }
    Model m;
    if (validate_state(c, &s, &m, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the blob's state is refused: %s", fn, c->msg);
        return INST_ERROR;
    }
    SavedState *saved = *state ? (SavedState *)*state : malloc(sizeof *saved);
    if (!saved) {
        LOG_ERR(c, "%s: out of memory", fn);
        return INST_ERROR;
    }
    saved->magic = STATE_MAGIC;
    saved->s = s;
    *state = saved;
    return INST_OK;
}

/* The layout of the state, for the interface token (gen_model_description). */
size_t inst_state_layout_size(void) { return sizeof(DynState); }
