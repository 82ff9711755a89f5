/* The ConstantForceDEA FMU's binding of the instance core: its one
 * variable table, its units, the structs the table's fields live in and
 * the model hooks the core calls (model_api.h).  The physics is
 * dea_model.c; this header only says how the FMU shows it. */
#ifndef DEA_BINDING_H
#define DEA_BINDING_H

#include "dea_model.h"
#include "dea_variables.h"
#include "solver_variables.h"
#include "var_table.h"

#define MODEL_IDENTIFIER "ConstantForceDEA"
#define MODEL_NAME "ConstantForceDEA"
#define MODEL_DESCRIPTION                                                                                       \
    "Constant-force dielectric elastomer actuator: pure-shear VHB film (RC circuit, Maxwell force, QLV "       \
    "Ogden/Prony film) in parallel with a compliant double slider-crank frame, the platform position imposed"

/* The DefaultExperiment, and the tolerance used when none is given. */
#define MODEL_DEFAULT_START 0.0
#define MODEL_DEFAULT_STOP 60.0
#define MODEL_DEFAULT_STEP 0.001
#define MODEL_DEFAULT_TOLERANCE 1e-6

/* Continuous states (Model Exchange; in Co-Simulation CVODE solves the
 * first MODEL_NSOLVED and integrates the rest as quadratures). */
#define MODEL_NSTATES DEA_NSTATES
#define MODEL_NSOLVED DEA_NODE /* of a two-term film; model_solver_split says it at run time */
#define MODEL_NINPUTS 4
/* Root functions for an early return in FMI 3 Co-Simulation: the film
 * losing tension (F_f = 0) and the field reaching film.E_breakdown. */
#define MODEL_NROOTS 2
#define MODEL_NEVENT_ROOTS 0
#define MODEL_NEVENT_INDICATORS 0

/* Value references of the inputs, used by name in the binding. */
#define VR_V_B 1
#define VR_X 2
#define VR_V 3
#define VR_A 4

/* Dependencies: the inputs in table order, the states as in dea_model.h */
#define DEP_V_B DEP_IN(0)
#define DEP_X DEP_IN(1)
#define DEP_V DEP_IN(2)
#define DEP_A DEP_IN(3)
#define DEP_U DEP_ST(ST_U)
#define DEP_H (DEP_ST(ST_H1) | DEP_ST(ST_H2) | DEP_ST(ST_H3) | DEP_ST(ST_H4))

typedef DeaParams ModelParams;
typedef DeaInputs ModelInputs;
typedef DeaOutputs ModelOutputs;
typedef DeaModel Model;
typedef DeaChargeRef ModelReference;        /* the configuration the charge deficit refers to */
typedef DeaOutputPartials ModelOutputPartials;

/* The structs of the table's groups (var_table.h). */
#define VAR_STRUCT_MODEL_INPUT DeaInputs
#define VAR_STRUCT_MODEL_OUTPUT DeaOutputs
#define VAR_STRUCT_MODEL_PARAMETER DeaParams
#define VAR_STRUCT_SOLVER_PARAMETER SolverParams
#define VAR_STRUCT_COUNTER_OUTPUT SolverCounters

/* The film's outputs and parameters live in the binding's structs as they are named. */
#define DEA_FIELD(f) f
/* The energies' states, for DEA_OUTPUT_DEPS (dea_variables.h). */
#define DEP_ENERGY(name) DEP_ST(ST_##name)

#define MODEL_VARIABLES(X) \
    X(VR_V_B, "V_B", REAL, INPUT, CONTINUOUS, EXACT, MODEL, V_B, "V", 0.0, RANGE_ANY, DEP_NONE, 0, "Voltage of the ideal HV source") \
    X(VR_X, "x", REAL, INPUT, CONTINUOUS, EXACT, MODEL, x, "m", 0.014, RANGE_ANY, DEP_NONE, 0, "Actuator length = film length = slider position r_s, imposed; from the instant it is set (a step's start, or when the environment sets it in Model Exchange) the film follows x + v*tau + a*tau^2/2") \
    X(VR_V, "v", REAL, INPUT, CONTINUOUS, EXACT, MODEL, v, "m/s", 0.0, RANGE_ANY, DEP_NONE, 0, "Platform velocity dx/dt at the instant x, v and a are set") \
    X(VR_A, "a", REAL, INPUT, CONTINUOUS, EXACT, MODEL, a, "m/s2", 0.0, RANGE_ANY, DEP_NONE, 0, "Platform acceleration d2x/dt2, held until the inputs are set again") \
    DEA_OUTPUT_ROWS(X, DEA_FIELD) \
    \
    SOLVER_COUNTER_ROWS(X) \
    \
    X(141, "state.q", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_U, "C", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: the charge on the electrodes (eq. 4), the same in every interface (Co-Simulation integrates it internally as its deficit from k C_DE(x) V_B, k = R_L / (R_E + R_L))") \
    X(142, "state.h1", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H1, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 1, sigma_21 - c1 sigma_e (eqs. 19-22); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(143, "state.h2", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H2, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 2, sigma_22 - c2 sigma_e (eqs. 19-22); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(144, "state.h3", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H3, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 3 (0 unless prony.c3 > 0); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(145, "state.h4", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H4, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 4 (0 unless prony.c4 > 0); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(151, "der(state.q)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_U, "A", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 141, "Rate of the charge, (V_B - q / C_DE) / R_E - q / (C_DE R_L) (eq. 4)") \
    X(152, "der(state.h1)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H1, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H1), 142, "Rate of the branch-1 history, -nu1 (c1 sigma_e + h1)") \
    X(153, "der(state.h2)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H2, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H2), 143, "Rate of the branch-2 history, -nu2 (c2 sigma_e + h2)") \
    X(154, "der(E_B)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_EB, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 116, "Power from the source, V_B i_B") \
    X(155, "der(E_RE)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_ERE, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 117, "Power lost in the electrodes, R_E i_B^2") \
    X(156, "der(E_RL)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_ERL, "W", 0, RANGE_ANY, DEP_X | DEP_U, 118, "Power lost by leakage, V_DE^2 / R_L") \
    X(157, "der(W_em)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_WEM, "W", 0, RANGE_ANY, DEP_X | DEP_V | DEP_U, 119, "Electrical power turned into mechanical work, -F_em v") \
    X(158, "der(state.h3)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H3, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H3), 144, "Rate of the branch-3 history, -nu3 (c3 sigma_e + h3)") \
    X(159, "der(state.h4)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H4, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H4), 145, "Rate of the branch-4 history, -nu4 (c4 sigma_e + h4)") \
    \
    DEA_PARAMETER_ROWS(X, DEA_FIELD) \
    \
    SOLVER_PARAMETER_ROWS(X)

#define MODEL_UNITS(U) DEA_UNITS(U)

#endif
