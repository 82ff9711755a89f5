/* The variable table of the model binding (MODEL_VARIABLES), its lookup by
 * value reference, and where each stored variable lives in a DynState:
 * below every unit that gets, sets, checks or saves a variable. */
#include "core_internal.h"

#include <stddef.h>

const VarInfo core_var_table[] = {MODEL_VARIABLES(VAR_INFO)};
const size_t core_nvars = sizeof core_var_table / sizeof core_var_table[0];

const VarInfo *core_find_var(unsigned vr)
{
    size_t lo = 0, hi = core_nvars; /* the table is sorted by value reference */
    while (lo < hi) {
        const size_t mid = (lo + hi) / 2;
        if (core_var_table[mid].vr == vr) return &core_var_table[mid];
        if (core_var_table[mid].vr < vr) lo = mid + 1;
        else hi = mid;
    }
    return NULL;
}

/* Where a stored variable lives in a state (NULL for the computed locals). */
char *core_var_address(DynState *s, const VarInfo *v)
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

double core_stored_value(DynState *s, const VarInfo *v)
{
    const char *a = core_var_address(s, v);
    return v->type == VT_REAL ? *(const double *)a : (double)*(const int *)a;
}

static const char *type_name(VarType t) { return t == VT_REAL ? "Real" : t == VT_INTEGER ? "Integer" : "Boolean"; }

const VarInfo *core_lookup(Instance *c, const char *fn, unsigned vr, VarType type)
{
    const VarInfo *v = core_find_var(vr);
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
    const VarInfo *v = core_find_var(vr[0]);
    if (v)
        LOG_ERR(c, "%s: value reference %u (%s) is a %s, not a %s (this FMU has no %s variables)", fn, vr[0], v->name,
                type_name(v->type), type, type);
    else LOG_ERR(c, "%s: unknown value reference %u (this FMU has no %s variables)", fn, vr[0], type);
    return INST_ERROR;
}

