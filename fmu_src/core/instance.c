/* The version-neutral instance core (core_api.h), on one model binding
 * (model_api.h).  Shape (after the Modelica Reference-FMUs' split of the
 * instance from its FMI 2 / FMI 3 functions, with CVODE instead of their
 * Euler steps): the shims check their standard's call-state masks and call
 * in here; every value rule, the stepping policy and the state format are
 * here, once for every interface.
 *
 * The dynamic state that an FMU state saves and the serialized blob holds is
 * DynState: plain data, no pointers. */
#include "core_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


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

/* ---- defaults, model and solver ------------------------------------------------ */

static void set_defaults(DynState *s, InstKind kind)
{
    memset(s, 0, sizeof *s);
    for (size_t i = 0; i < core_nvars; ++i) {
        const VarInfo *v = &core_var_table[i];
        if (v->causality == VC_OUTPUT || v->causality == VC_LOCAL) continue;
        char *a = core_var_address(s, v);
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
int core_build_model(const DynState *s, Model *m, char *msg, size_t len)
{
    for (size_t i = 0; i < core_nvars; ++i) {
        const VarInfo *v = &core_var_table[i];
        if (v->causality != VC_PARAMETER) continue;
        if (var_range_check(v->range, v->name, core_stored_value((DynState *)s, v), msg, len) != 0) return -1;
    }
    return model_build(&s->params, m, msg, len);
}

InstStatus core_refresh_outputs(Instance *c, const char *fn)
{
    if (!c->s.outputs_dirty) return INST_OK;
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    return core_update_outputs(c, fn);
}

InstStatus core_ensure_model(Instance *c, const char *fn)
{
    if (c->model_valid) return INST_OK;
    if (core_build_model(&c->s, &c->model, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: parameter refused: %s", fn, c->msg);
        return INST_ERROR;
    }
    c->model_valid = 1;
    return INST_OK;
}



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
static double cb_fast_rate(double t, void *user)
{
    const StepContext *k = user;
    return model_fast_rate(k->model, &k->traj, t);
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

static Solver *new_solver(Instance *c, int n_solved, int n_quad)
{
    const SolverProblem problem = {n_solved, n_quad,   MODEL_NROOTS, cb_rhs,      cb_jacobian,
                                   cb_quadratures, cb_roots, c->ctx,       cb_fast_rate};
    return solver_create(&problem, c->msg, sizeof c->msg);
}

InstStatus core_fit_solver(Instance *c, const char *fn)
{
    /* the split is the model's (its parameters may ask CVODE to solve more
     * states): the solver is made again when it changes, before a restart */
    int want_solved, want_quad, n_solved, n_quad;
    model_solver_split(&c->model, &want_solved, &want_quad);
    solver_shape(c->solver, &n_solved, &n_quad);
    if (want_solved == n_solved && want_quad == n_quad) return INST_OK;
    Solver *fresh = new_solver(c, want_solved, want_quad);
    if (!fresh) {
        LOG_ERR(c, "%s: %s", fn, c->msg);
        return INST_ERROR;
    }
    solver_free(c->solver);
    c->solver = fresh;
    return INST_OK;
}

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
    ctx->checked_until = -INFINITY; /* no trajectory checked yet */
    c->ctx = ctx;
    if (kind == KIND_CO_SIMULATION) {
        c->solver = new_solver(c, MODEL_NSOLVED, MODEL_NSTATES - MODEL_NSOLVED);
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

/* ---- initialisation, termination, reset ------------------------------------------ */

InstStatus inst_exit_init(Instance *c, const char *fn)
{
    if (core_ensure_model(c, fn) != INST_OK) return INST_ERROR;
    if (model_check_inputs(&c->model, &c->s.inputs, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: initial %s", fn, c->msg);
        return INST_ERROR;
    }
    /* the initial state is built aside and taken only if every output is
     * finite: otherwise the instance stays in initialisation, fixable */
    DynState next = c->s;
    core_initial_state(&c->model, next.kind, &next.inputs, next.y, &next.ref);
    next.time = next.last_successful_time = next.start_time;
    next.tau_out = 0.0;
    next.traj = (ModelTrajectory){next.start_time, next.inputs};
    next.restart_pending = 1;
    if (next.kind == KIND_MODEL_EXCHANGE) core_me_measure_from_here(&c->model, &next);
    next.mode = next.kind == KIND_CO_SIMULATION ? MODE_STEP_COMPLETE : MODE_EVENT;
    if (core_compute_outputs(c, &next, &next.outputs, &next.counters, c->msg, sizeof c->msg) != 0) {
        LOG_ERR(c, "%s: the initial state is refused: %s", fn, c->msg);
        return INST_ERROR;
    }
    next.outputs_dirty = 0;
    /* Co-Simulation: the solver made for the model's split now, so that no
     * step allocates (a real-time loop's first step would otherwise pay for
     * it: 25,000 instructions) */
    if (c->solver && core_fit_solver(c, fn) != INST_OK) return INST_ERROR;
    c->s = next;
    return core_check_warnings(c, c->s.time);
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
double core_clock_resolution(double t)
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
