/* The machinery of an FMU's one variable table.  Each FMU's binding defines
 * MODEL_VARIABLES(X), one X(...) row per variable:
 *
 * X(vr, name, type, causality, variability, initial, group, field, unit, start, range, dep, der, description)
 *   type         REAL | INTEGER | BOOLEAN
 *   causality    INPUT | OUTPUT | PARAMETER | LOCAL
 *   variability  CONTINUOUS | DISCRETE | FIXED
 *   initial      EXACT | CALCULATED
 *   group        where the value lives: MODEL (the model's inputs, outputs or
 *                parameters, by causality), SOLVER (the instance's solver
 *                settings), COUNTER (the instance's solver counters), STATE
 *                (field = index into the continuous states) or DERIVATIVE
 *                (field = index of the state it is the derivative of) or
 *                INDICATOR (field = index of the event indicator)
 *   range        VarRange of a parameter, checked when it is set and restored
 *   dep          what an output or derivative depends on at the same instant:
 *                DEP_IN(k) the k-th input, DEP_ST(k) the k-th continuous state
 *   der          for a derivative, the value reference of its state (0 otherwise)
 *
 * From it follow the value references, the get/set dispatch, the range
 * checks, the continuous states of Model Exchange and both
 * modelDescription.xml files (gen_model_description.c). */
#ifndef VAR_TABLE_H
#define VAR_TABLE_H

#include <stddef.h>

typedef enum { VT_REAL, VT_INTEGER, VT_BOOLEAN } VarType;
typedef enum { VC_INPUT, VC_OUTPUT, VC_PARAMETER, VC_LOCAL } VarCausality;
typedef enum { VV_CONTINUOUS, VV_DISCRETE, VV_FIXED } VarVariability;
typedef enum { VI_EXACT, VI_CALCULATED } VarInitial;
typedef enum { VG_MODEL, VG_SOLVER, VG_COUNTER, VG_STATE, VG_DERIVATIVE, VG_INDICATOR } VarGroup;

/* The physical range of one parameter. */
typedef enum {
    RANGE_ANY,          /* any finite value */
    RANGE_POSITIVE,     /* (0, inf) */
    RANGE_NONNEGATIVE,  /* [0, inf) */
    RANGE_AT_LEAST_ONE, /* [1, inf) */
    RANGE_FRACTION,     /* [0, 1] */
    RANGE_BOOLEAN,      /* false or true */
    RANGE_COUNT,        /* integer >= 1 */
    RANGE_BDF_ORDER,    /* integer 1 to 5 */
    RANGE_DEFORMATION,  /* integer 0 to 2: pure shear, uniaxial, equibiaxial */
    RANGE_MAX_STEPS,    /* integer 1 to SOLVER_MAX_STEPS_LIMIT */
    RANGE_FAIL_COUNT,   /* integer 1 to SOLVER_MAX_FAILS_LIMIT */
    RANGE_STEP_LIMIT    /* 0 (no limit) or [SOLVER_H_MAX_FLOOR, inf) */
} VarRange;

#define DEP_NONE 0u
#define DEP_IN(k) (1u << (k))        /* the k-th input (at most 8) */
#define DEP_ST(k) (1u << (8 + (k)))  /* the k-th continuous state (at most 16) */

typedef struct {
    unsigned vr;
    const char *name;
    VarType type;
    VarCausality causality;
    VarVariability variability;
    VarInitial initial;
    VarGroup group;
    size_t offset; /* into the struct of its group, or an index for STATE and DERIVATIVE */
    const char *unit;
    double start;
    VarRange range;
    unsigned dep;
    unsigned der;
    const char *description;
} VarInfo;

/* One unit: name, then SI exponents kg, m, s, A, rad. */
typedef struct {
    const char *name;
    int kg, m, s, A, rad;
} UnitInfo;

/* 0 if value lies in range, else -1 with "name = value is out of range:
 * allowed range is ..." in msg. */
int var_range_check(VarRange range, const char *name, double value, char *msg, size_t msg_len);

/* Expansion of a table row into a VarInfo, given the struct of each group:
 * the binding defines VAR_STRUCT_MODEL_INPUT, VAR_STRUCT_MODEL_OUTPUT,
 * VAR_STRUCT_MODEL_PARAMETER, VAR_STRUCT_SOLVER_PARAMETER and
 * VAR_STRUCT_COUNTER_OUTPUT. */
#define VAR_CTYPE_REAL double
#define VAR_CTYPE_INTEGER int
#define VAR_CTYPE_BOOLEAN int
#define VAR_TYPE_REAL VT_REAL
#define VAR_TYPE_INTEGER VT_INTEGER
#define VAR_TYPE_BOOLEAN VT_BOOLEAN
#define VAR_CAUS_INPUT VC_INPUT
#define VAR_CAUS_OUTPUT VC_OUTPUT
#define VAR_CAUS_PARAMETER VC_PARAMETER
#define VAR_CAUS_LOCAL VC_LOCAL
#define VAR_VARIAB_CONTINUOUS VV_CONTINUOUS
#define VAR_VARIAB_DISCRETE VV_DISCRETE
#define VAR_VARIAB_FIXED VV_FIXED
#define VAR_INIT_EXACT VI_EXACT
#define VAR_INIT_CALCULATED VI_CALCULATED
#define VAR_GROUP_MODEL VG_MODEL
#define VAR_GROUP_SOLVER VG_SOLVER
#define VAR_GROUP_COUNTER VG_COUNTER
#define VAR_GROUP_STATE VG_STATE
#define VAR_GROUP_DERIVATIVE VG_DERIVATIVE
#define VAR_GROUP_INDICATOR VG_INDICATOR

#define VAR_OFFSET_MODEL(caus, field) offsetof(VAR_STRUCT_MODEL_##caus, field)
#define VAR_OFFSET_SOLVER(caus, field) offsetof(VAR_STRUCT_SOLVER_##caus, field)
#define VAR_OFFSET_COUNTER(caus, field) offsetof(VAR_STRUCT_COUNTER_##caus, field)
#define VAR_OFFSET_STATE(caus, field) (field)
#define VAR_OFFSET_DERIVATIVE(caus, field) (field)
#define VAR_OFFSET_INDICATOR(caus, field) (field)

#define VAR_INFO(vr, name, type, caus, variab, init, group, field, unit, start, range, dep, der, desc)            \
    {vr, name, VAR_TYPE_##type, VAR_CAUS_##caus, VAR_VARIAB_##variab, VAR_INIT_##init, VAR_GROUP_##group,        \
     VAR_OFFSET_##group(caus, field), unit, start, range, dep, der, desc},

#define UNIT_INFO(name, kg, m, s, A, rad) {name, kg, m, s, A, rad},

#endif
