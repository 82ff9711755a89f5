/* The ConstantForceDEA_Load FMU's binding of the instance core: the
 * actuator driving a load (load_model.h), its variable table and units.
 * The film's outputs and parameters are the first FMU's rows
 * (dea_variables.h), here evaluated at the platform's state. */
#ifndef LOAD_BINDING_H
#define LOAD_BINDING_H

#include "dea_variables.h"
#include "load_model.h"
#include "solver_variables.h"
#include "var_table.h"

#define MODEL_IDENTIFIER "ConstantForceDEA_Load"
#define MODEL_NAME "ConstantForceDEA_Load"
#define MODEL_DESCRIPTION                                                                                       \
    "Constant-force dielectric elastomer actuator driving a load: the film and frame of ConstantForceDEA with " \
    "the platform free (eq. 30), a built-in mass-spring-damper load, an external force input and end stops"

#define MODEL_DEFAULT_START 0.0
#define MODEL_DEFAULT_STOP 10.0
#define MODEL_DEFAULT_STEP 0.001
#define MODEL_DEFAULT_TOLERANCE 1e-6

#define MODEL_NSTATES LOAD_NSTATES
#define MODEL_NSOLVED LOAD_NSOLVED
#define MODEL_NQUAD LOAD_NQUAD /* h3, h4 after them: unused by the seed's film */
#define MODEL_NINPUTS LOAD_NINPUTS
/* Root functions: the stops' events first (always watched; in Model
 * Exchange they are the event indicators), then the first FMU's early
 * returns (the film losing tension, the breakdown field). */
#define MODEL_NROOTS LOAD_NROOTS
#define MODEL_NEVENT_ROOTS LOAD_NEVENT_ROOTS
#define MODEL_NEVENT_INDICATORS LOAD_NEVENT_ROOTS

#define VR_V_B 1
#define VR_F_EXT 2

#define DEP_V_B DEP_IN(LIN_V_B)
#define DEP_F_EXT DEP_IN(LIN_F_EXT)
#define DEP_U DEP_ST(LS_U)
#define DEP_H (DEP_ST(LS_H1) | DEP_ST(LS_H2) | DEP_ST(LS_H3) | DEP_ST(LS_H4))
#define DEP_X DEP_ST(LS_X)
#define DEP_V DEP_ST(LS_V)
/* the acceleration (and the stops' force) depends on every force */
#define DEP_A (DEP_F_EXT | DEP_U | DEP_H | DEP_X | DEP_V)

typedef LoadParams ModelParams;
typedef LoadInputs ModelInputs;
typedef LoadOutputs ModelOutputs;
typedef LoadModel Model;
typedef LoadRef ModelReference; /* the voltage the charge deficit refers to, and the contact */
typedef LoadOutputPartials ModelOutputPartials;

#define VAR_STRUCT_MODEL_INPUT LoadInputs
#define VAR_STRUCT_MODEL_OUTPUT LoadOutputs
#define VAR_STRUCT_MODEL_PARAMETER LoadParams
#define VAR_STRUCT_SOLVER_PARAMETER SolverParams
#define VAR_STRUCT_COUNTER_OUTPUT SolverCounters

/* The film's outputs are LoadOutputs.film, its parameters LoadParams.film. */
#define LOAD_FILM_FIELD(f) film.f
/* The energies' states, for DEA_OUTPUT_DEPS (dea_variables.h): what the film's outputs depend
 * on, now that x and v are states. */
#define DEP_ENERGY(name) DEP_ST(LS_##name)

#define MODEL_VARIABLES(X) \
    X(VR_V_B, "V_B", REAL, INPUT, CONTINUOUS, EXACT, MODEL, V_B, "V", 0.0, RANGE_ANY, DEP_NONE, 0, "Voltage of the ideal HV source, held until set again") \
    X(VR_F_EXT, "F_ext", REAL, INPUT, CONTINUOUS, EXACT, MODEL, F_ext, "N", 0.0, RANGE_ANY, DEP_NONE, 0, "External force on the platform, positive outward (towards larger x), held until set again") \
    DEA_OUTPUT_ROWS(X, LOAD_FILM_FIELD) \
    \
    SOLVER_COUNTER_ROWS(X) \
    \
    X(141, "state.q", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, LS_U, "C", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: the charge on the electrodes (eq. 4), the same in every interface (Co-Simulation integrates it internally as its deficit from k C_DE(x) V_B, k = R_L / (R_E + R_L))") \
    X(142, "state.h1", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, LS_H1, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 1 (eqs. 19-22); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(143, "state.h2", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, LS_H2, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 2 (eqs. 19-22); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(144, "state.h3", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, LS_H3, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 3 (0 unless prony.c3 > 0); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(145, "state.h4", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, LS_H4, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 4 (0 unless prony.c4 > 0); in Model Exchange its change since the last event (the FMU measures it from its value there)") \
    X(161, "x", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, x, "m", 0, RANGE_ANY, DEP_X, 0, "Platform position = actuator length = slider position r_s (a state)") \
    X(162, "v", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, v, "m/s", 0, RANGE_ANY, DEP_V, 0, "Platform velocity (a state)") \
    X(163, "a", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, a, "m/s2", 0, RANGE_ANY, DEP_A, 0, "Platform acceleration from the equation of motion (eq. 30 with the platform free); 0 at a stop") \
    X(164, "F_stop", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_stop, "N", 0, RANGE_ANY, DEP_A, 0, "Contact force of the end stops on the platform, positive outward (>= 0 at stop.x_min, <= 0 at stop.x_max, 0 when free)") \
    X(165, "F_load", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_load, "N", 0, RANGE_ANY, DEP_X | DEP_V, 0, "Force of the built-in load's spring, damper and constant force on the platform, load.F0 - load.k (x - load.x0) - load.c v, positive outward") \
    X(166, "E_kin", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_kin, "J", 0, RANGE_ANY, DEP_V, 0, "Kinetic energy of the moving mass, (m_s + m_eq + load.m) v^2 / 2") \
    X(167, "U_load", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, U_load, "J", 0, RANGE_ANY, DEP_X, 0, "Potential energy of the load: load.k (x - load.x0)^2 / 2 - load.F0 (x - x_start) + (m_s + m_eq + load.m) g (x - x_start)") \
    X(168, "W_ext", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, W_ext, "J", 0, RANGE_ANY, DEP_ST(LS_WEXT), 0, "Work done by F_ext since initialisation, int F_ext v dt") \
    X(169, "E_damp", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_damp, "J", 0, RANGE_ANY, DEP_ST(LS_EDAMP), 0, "Energy dissipated in the load's damper, int load.c v^2 dt") \
    X(170, "W_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, W_ve, "J", 0, RANGE_ANY, DEP_ST(LS_WVE), 0, "Work done on the viscoelastic film (stored and dissipated), int F_ve v dt") \
    X(171, "E_impact", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_impact, "J", 0, RANGE_ANY, DEP_ST(LS_EIMP), 0, "Kinetic energy lost in impacts on the stops (restitution stop.e) and in coming to rest there") \
    X(175, "stop.indicator_min", REAL, LOCAL, CONTINUOUS, CALCULATED, INDICATOR, 0, "1", 0, RANGE_ANY, DEP_NONE, 0, "Event indicator of stop.x_min, only its sign matters: (x - stop.x_min) / (stop.x_max - stop.x_min) while free, F_stop / 1 N at rest on the stop") \
    X(176, "stop.indicator_max", REAL, LOCAL, CONTINUOUS, CALCULATED, INDICATOR, 1, "1", 0, RANGE_ANY, DEP_NONE, 0, "Event indicator of stop.x_max, only its sign matters: (stop.x_max - x) / (stop.x_max - stop.x_min) while free, -F_stop / 1 N at rest on the stop") \
    X(181, "der(state.q)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_U, "A", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 141, "Rate of the charge, (V_B - q / C_DE) / R_E - q / (C_DE R_L) (eq. 4)") \
    X(182, "der(state.h1)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_H1, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(LS_H1), 142, "Rate of the branch-1 history") \
    X(183, "der(state.h2)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_H2, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(LS_H2), 143, "Rate of the branch-2 history") \
    X(184, "der(x)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_X, "m/s", 0, RANGE_ANY, DEP_V, 161, "Platform velocity (0 at a stop)") \
    X(185, "der(v)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_V, "m/s2", 0, RANGE_ANY, DEP_A, 162, "Platform acceleration, eq. (30) with the platform free") \
    X(186, "der(E_B)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_EB, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 116, "Power from the source, V_B i_B") \
    X(187, "der(E_RE)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_ERE, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 117, "Power lost in the electrodes, R_E i_B^2") \
    X(188, "der(E_RL)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_ERL, "W", 0, RANGE_ANY, DEP_X | DEP_U, 118, "Power lost by leakage, V_DE^2 / R_L") \
    X(189, "der(W_em)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_WEM, "W", 0, RANGE_ANY, DEP_X | DEP_V | DEP_U, 119, "Electrical power turned into mechanical work, -F_em v") \
    X(190, "der(W_ext)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_WEXT, "W", 0, RANGE_ANY, DEP_F_EXT | DEP_V, 168, "Power of the external force, F_ext v") \
    X(191, "der(E_damp)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_EDAMP, "W", 0, RANGE_ANY, DEP_V, 169, "Power dissipated in the load's damper, load.c v^2") \
    X(192, "der(W_ve)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_WVE, "W", 0, RANGE_ANY, DEP_X | DEP_H | DEP_V, 170, "Power into the viscoelastic film, F_ve v") \
    X(193, "der(E_impact)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_EIMP, "W", 0, RANGE_ANY, DEP_NONE, 171, "0: the impacts' losses are events") \
    X(194, "der(state.h3)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_H3, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(LS_H3), 144, "Rate of the branch-3 history") \
    X(195, "der(state.h4)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, LS_H4, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(LS_H4), 145, "Rate of the branch-4 history") \
    \
    DEA_PARAMETER_ROWS(X, LOAD_FILM_FIELD) \
    X(261, "x_start", REAL, PARAMETER, FIXED, EXACT, MODEL, x_start, "m", 0.014, RANGE_POSITIVE, DEP_NONE, 0, "Initial platform position, at rest, between the stops") \
    X(271, "load.m", REAL, PARAMETER, FIXED, EXACT, MODEL, load.m, "kg", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Mass of the built-in load, moving with the platform") \
    X(272, "load.k", REAL, PARAMETER, FIXED, EXACT, MODEL, load.k, "N/m", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the built-in load's spring") \
    X(273, "load.x0", REAL, PARAMETER, FIXED, EXACT, MODEL, load.x0, "m", 0.0, RANGE_ANY, DEP_NONE, 0, "Free length of the load's spring: its force is load.k (load.x0 - x)") \
    X(274, "load.c", REAL, PARAMETER, FIXED, EXACT, MODEL, load.c, "N.s/m", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Damping coefficient of the built-in load") \
    X(275, "load.F0", REAL, PARAMETER, FIXED, EXACT, MODEL, load.F0, "N", 0.0, RANGE_ANY, DEP_NONE, 0, "Constant outward force of the built-in load") \
    X(281, "stop.x_min", REAL, PARAMETER, FIXED, EXACT, MODEL, stop.x_min, "m", 0.012, RANGE_POSITIVE, DEP_NONE, 0, "Inner end stop: the platform never goes below it") \
    X(282, "stop.x_max", REAL, PARAMETER, FIXED, EXACT, MODEL, stop.x_max, "m", 0.038, RANGE_POSITIVE, DEP_NONE, 0, "Outer end stop: the platform never goes beyond it (equal to stop.x_min: clamped)") \
    X(283, "stop.e", REAL, PARAMETER, FIXED, EXACT, MODEL, stop.e, "1", 0.0, RANGE_FRACTION, DEP_NONE, 0, "Coefficient of restitution of the stops, v+ = -e v- (0: the platform stays at the stop it hits)") \
    SOLVER_PARAMETER_ROWS(X)

#define MODEL_UNITS(U) \
    DEA_UNITS(U) \
    U("N/m", 1, 0, -2, 0, 0) \
    U("N.s/m", 1, 0, -1, 0, 0)

#endif
