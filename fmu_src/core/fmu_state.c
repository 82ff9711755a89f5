/* The FMU state: get, set, free, validate, serialize. (instance core, core_internal.h) */
#include "core_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- FMU state ----------------------------------------------------------------------- */

InstStatus inst_get_state(Instance *c, const char *fn, void **state)
{
    core_me_settle_inputs(c);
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
                         s->input_jump, s->inputs_pending, s->stiffness_ref_set};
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
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(s->me_offset[i]))
            return snprintf(msg, len, "the offset of state %d = %g is not finite", i, s->me_offset[i]), -1;
    for (int i = 0; i < MODEL_NSTATES; ++i)
        if (!isfinite(s->stiffness_ref[i]))
            return snprintf(msg, len, "stiffness reference %d = %g is not finite", i, s->stiffness_ref[i]), -1;
    for (size_t i = 0; i < core_nvars; ++i) {
        const VarInfo *v = &core_var_table[i];
        if (v->causality == VC_INPUT || v->causality == VC_LOCAL) continue;
        const double value = core_stored_value((DynState *)s, v);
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
    if (core_build_model(s, m, msg, len) != 0) return -1;
    if (!isfinite(s->traj.t0)) return snprintf(msg, len, "its trajectory's time is not finite"), -1;
    for (size_t i = 0; i < core_nvars; ++i) {
        const VarInfo *v = &core_var_table[i];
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
        const ModelTrajectory tr = core_output_trajectory(s, &t);
        const ModelInputs at = model_inputs_at(&tr, t);
        if (model_check_inputs(&c->model, &at, c->msg, sizeof c->msg) == 0 &&
            core_compute_outputs(c, s, &o, &k, c->msg, sizeof c->msg) != 0) {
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
