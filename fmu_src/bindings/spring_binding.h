/* LoadSpringDamper: a small second FMU on the same instance core, a
 * spring-damper force element for co-simulation with
 * ConstantForceDEA_Load (its F output drives F_ext, the platform's x and v
 * drive its inputs).  Its one state is the work its force has done on the
 * platform, so that a master can close the energy balance across FMUs. */
#ifndef SPRING_BINDING_H
#define SPRING_BINDING_H

#include <stddef.h>

#include "solver_variables.h"
#include "var_table.h"

#define MODEL_IDENTIFIER "LoadSpringDamper"
#define MODEL_NAME "LoadSpringDamper"
#define MODEL_DESCRIPTION                                                                                      \
    "Spring-damper load for co-simulation with ConstantForceDEA_Load: F = F0 - k (x - x0) - c v on the "      \
    "platform (positive outward), x and v its inputs, held over each step"

#define MODEL_DEFAULT_START 0.0
#define MODEL_DEFAULT_STOP 10.0
#define MODEL_DEFAULT_STEP 0.001
#define MODEL_DEFAULT_TOLERANCE 1e-6

#define MODEL_NSTATES 1
#define MODEL_NSOLVED 1
#define MODEL_NINPUTS 2
#define MODEL_NROOTS 0
#define MODEL_NEVENT_ROOTS 0
#define MODEL_NEVENT_INDICATORS 0

enum { SP_W };       /* the state: work of the force on the platform (J) */
enum { SIN_X, SIN_V }; /* the inputs, for the partials */

typedef struct {
    double k, x0, c, F0;
} SpringParams;
typedef struct {
    double x, v;
} SpringInputs;
typedef struct {
    double F, P, W;
} SpringOutputs;
typedef SpringParams SpringModel;
typedef struct {
    int none; /* the state refers to nothing */
} SpringRef;
typedef struct {
    SpringOutputs by_input[MODEL_NINPUTS];
    SpringOutputs by_state[MODEL_NSTATES];
} SpringOutputPartials;

typedef SpringParams ModelParams;
typedef SpringInputs ModelInputs;
typedef SpringOutputs ModelOutputs;
typedef SpringModel Model;
typedef SpringRef ModelReference;
typedef SpringOutputPartials ModelOutputPartials;

#define VAR_STRUCT_MODEL_INPUT SpringInputs
#define VAR_STRUCT_MODEL_OUTPUT SpringOutputs
#define VAR_STRUCT_MODEL_PARAMETER SpringParams
#define VAR_STRUCT_SOLVER_PARAMETER SolverParams
#define VAR_STRUCT_COUNTER_OUTPUT SolverCounters

#define DEP_X DEP_IN(SIN_X)
#define DEP_V DEP_IN(SIN_V)

#define MODEL_VARIABLES(X) \
    X(1, "x", REAL, INPUT, CONTINUOUS, EXACT, MODEL, x, "m", 0.014, RANGE_ANY, DEP_NONE, 0, "Platform position, held over each step") \
    X(2, "v", REAL, INPUT, CONTINUOUS, EXACT, MODEL, v, "m/s", 0.0, RANGE_ANY, DEP_NONE, 0, "Platform velocity, held over each step") \
    X(101, "F", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F, "N", 0, RANGE_ANY, DEP_X | DEP_V, 0, "Force on the platform, F0 - k (x - x0) - c v, positive outward") \
    X(102, "P", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, P, "W", 0, RANGE_ANY, DEP_X | DEP_V, 0, "Power of the force on the platform, F v") \
    X(103, "W", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, W, "J", 0, RANGE_ANY, DEP_ST(SP_W), 0, "Work of the force on the platform since initialisation, int F v dt") \
    SOLVER_COUNTER_ROWS(X) \
    X(151, "der(W)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, SP_W, "W", 0, RANGE_ANY, DEP_X | DEP_V, 103, "Power of the force, F v") \
    X(201, "k", REAL, PARAMETER, FIXED, EXACT, MODEL, k, "N/m", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Spring stiffness") \
    X(202, "x0", REAL, PARAMETER, FIXED, EXACT, MODEL, x0, "m", 0.0, RANGE_ANY, DEP_NONE, 0, "Free length: the spring's force is k (x0 - x)") \
    X(203, "c", REAL, PARAMETER, FIXED, EXACT, MODEL, c, "N.s/m", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Damping coefficient") \
    X(204, "F0", REAL, PARAMETER, FIXED, EXACT, MODEL, F0, "N", 0.0, RANGE_ANY, DEP_NONE, 0, "Constant outward force") \
    SOLVER_PARAMETER_ROWS(X)

#define MODEL_UNITS(U) \
    U("m", 0, 1, 0, 0, 0) \
    U("s", 0, 0, 1, 0, 0) \
    U("m/s", 0, 1, -1, 0, 0) \
    U("N", 1, 1, -2, 0, 0) \
    U("N/m", 1, 0, -2, 0, 0) \
    U("N.s/m", 1, 0, -1, 0, 0) \
    U("W", 1, 2, -3, 0, 0) \
    U("J", 1, 2, -2, 0, 0)

#endif
