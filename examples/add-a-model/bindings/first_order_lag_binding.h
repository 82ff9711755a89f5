/* FirstOrderLag: the smallest model on the instance core, the example of
 * README.md's "How to add a model or a subsystem".  One input u, held over
 * each step; one state y with dy/dt = (u - y) / tau; the output y.
 * tests/python/test_add_a_model.py builds it from this folder's models.txt
 * and checks it against its closed form in fmpy. */
#ifndef FIRST_ORDER_LAG_BINDING_H
#define FIRST_ORDER_LAG_BINDING_H

#include <stddef.h>

#include "solver_variables.h"
#include "var_table.h"

#define MODEL_IDENTIFIER "FirstOrderLag"
#define MODEL_NAME "FirstOrderLag"
#define MODEL_DESCRIPTION "First-order lag dy/dt = (u - y) / tau on the ConstantForceDEA instance core"

#define MODEL_DEFAULT_START 0.0
#define MODEL_DEFAULT_STOP 1.0
#define MODEL_DEFAULT_STEP 0.01
#define MODEL_DEFAULT_TOLERANCE 1e-6

#define MODEL_NSTATES 1
#define MODEL_NSOLVED 1
#define MODEL_NINPUTS 1
#define MODEL_NROOTS 0
#define MODEL_NEVENT_ROOTS 0
#define MODEL_NEVENT_INDICATORS 0

enum { LAG_Y };  /* the state */
enum { LAG_U };  /* the input, for the partials */

typedef struct {
    double tau, y0;
} LagParams;
typedef struct {
    double u;
} LagInputs;
typedef struct {
    double y;
} LagOutputs;
typedef struct {
    int none; /* the state refers to nothing */
} LagRef;
typedef struct {
    LagOutputs by_input[MODEL_NINPUTS];
    LagOutputs by_state[MODEL_NSTATES];
} LagOutputPartials;

typedef LagParams ModelParams;
typedef LagInputs ModelInputs;
typedef LagOutputs ModelOutputs;
typedef LagParams Model;
typedef LagRef ModelReference;
typedef LagOutputPartials ModelOutputPartials;

#define VAR_STRUCT_MODEL_INPUT LagInputs
#define VAR_STRUCT_MODEL_OUTPUT LagOutputs
#define VAR_STRUCT_MODEL_PARAMETER LagParams
#define VAR_STRUCT_SOLVER_PARAMETER SolverParams
#define VAR_STRUCT_COUNTER_OUTPUT SolverCounters

#define MODEL_VARIABLES(X) \
    X(1, "u", REAL, INPUT, CONTINUOUS, EXACT, MODEL, u, "1", 0.0, RANGE_ANY, DEP_NONE, 0, "Input, held over each step") \
    X(101, "y", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, y, "1", 0, RANGE_ANY, DEP_ST(LAG_Y), 0, "The lagged input") \
    SOLVER_COUNTER_ROWS(X) \
    X(151, "der(y)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LAG_Y, "1/s", 0, RANGE_ANY, DEP_IN(LAG_U) | DEP_ST(LAG_Y), 101, "(u - y) / tau") \
    X(201, "tau", REAL, PARAMETER, FIXED, EXACT, MODEL, tau, "s", 0.1, RANGE_POSITIVE, DEP_NONE, 0, "Time constant") \
    X(202, "y0", REAL, PARAMETER, FIXED, EXACT, MODEL, y0, "1", 0.0, RANGE_ANY, DEP_NONE, 0, "Initial value of y") \
    SOLVER_PARAMETER_ROWS(X)

#define MODEL_UNITS(U) \
    U("1", 0, 0, 0, 0, 0) \
    U("s", 0, 0, 1, 0, 0) \
    U("1/s", 0, 0, -1, 0, 0)

#endif
