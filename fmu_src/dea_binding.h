/* The ConstantForceDEA FMU's binding of the instance core: its one
 * variable table, its units, the structs the table's fields live in and
 * the model hooks the core calls (model_api.h).  The physics is
 * dea_model.c; this header only says how the FMU shows it. */
#ifndef DEA_BINDING_H
#define DEA_BINDING_H

#include "dea_model.h"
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
#define MODEL_NSOLVED DEA_NODE
#define MODEL_NINPUTS 4
/* Root functions for an early return in FMI 3 Co-Simulation: the film
 * losing tension (F_f = 0) and the field reaching film.E_breakdown. */
#define MODEL_NROOTS 2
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
#define DEP_H (DEP_ST(ST_H1) | DEP_ST(ST_H2))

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

#define MODEL_VARIABLES(X) \
    X(VR_V_B, "V_B", REAL, INPUT, CONTINUOUS, EXACT, MODEL, V_B, "V", 0.0, RANGE_ANY, DEP_NONE, 0, "Voltage of the ideal HV source") \
    X(VR_X, "x", REAL, INPUT, CONTINUOUS, EXACT, MODEL, x, "m", 0.014, RANGE_ANY, DEP_NONE, 0, "Actuator length = film length = slider position r_s, imposed; from the instant it is set (a step's start, or when the environment sets it in Model Exchange) the film follows x + v*tau + a*tau^2/2") \
    X(VR_V, "v", REAL, INPUT, CONTINUOUS, EXACT, MODEL, v, "m/s", 0.0, RANGE_ANY, DEP_NONE, 0, "Platform velocity dx/dt at the instant x, v and a are set") \
    X(VR_A, "a", REAL, INPUT, CONTINUOUS, EXACT, MODEL, a, "m/s2", 0.0, RANGE_ANY, DEP_NONE, 0, "Platform acceleration d2x/dt2, held until the inputs are set again") \
    X(101, "F_a", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_a, "N", 0, RANGE_ANY, DEP_X | DEP_A | DEP_U | DEP_H, 0, "Available thrust F_f + F_s, the force the user supplies at the platform") \
    X(102, "F_f", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_f, "N", 0, RANGE_ANY, DEP_X | DEP_U | DEP_H, 0, "Film force F_ve + F_em (eq. 5)") \
    X(103, "F_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_ve, "N", 0, RANGE_ANY, DEP_X | DEP_H, 0, "Viscoelastic film force (eq. 23)") \
    X(104, "F_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_em, "N", 0, RANGE_ANY, DEP_X | DEP_U, 0, "Maxwell force (eq. 7), negative") \
    X(105, "F_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F_s, "N", 0, RANGE_ANY, DEP_X | DEP_A, 0, "Frame force incl. platform inertia and gravity (eq. 38); 0 without frame") \
    X(106, "q", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, q, "C", 0, RANGE_ANY, DEP_X | DEP_U, 0, "Charge on the electrodes (eq. 4)") \
    X(107, "V_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, V_DE, "V", 0, RANGE_ANY, DEP_X | DEP_U, 0, "Voltage across the film, q / C_DE") \
    X(108, "i_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, i_B, "A", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 0, "Current drawn from the source, (V_B - V_DE) / R_E") \
    X(109, "C_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, C_DE, "F", 0, RANGE_ANY, DEP_X, 0, "Film capacitance (eq. 2)") \
    X(110, "lambda", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, lambda, "1", 0, RANGE_ANY, DEP_X, 0, "Stretch x / x_ref (eq. 1)") \
    X(111, "E_field", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_field, "V/m", 0, RANGE_ANY, DEP_X | DEP_U, 0, "Electric field V_DE / z in the film") \
    X(112, "z", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, z, "m", 0, RANGE_ANY, DEP_X, 0, "Film thickness z'/(lambda lambda_p) (eq. 1)") \
    X(113, "sigma_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, sigma_ve, "Pa", 0, RANGE_ANY, DEP_X | DEP_H, 0, "Viscoelastic Cauchy stress in x (eqs. 19-21)") \
    X(114, "P_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, P_B, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 0, "Power delivered by the source, V_B i_B") \
    X(115, "W_es", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, W_es, "J", 0, RANGE_ANY, DEP_X | DEP_U, 0, "Electrostatic energy stored in the film, q^2 / (2 C_DE)") \
    X(116, "E_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_B, "J", 0, RANGE_ANY, DEP_ST(ST_EB), 0, "Energy delivered by the source since initialisation, int V_B i_B dt") \
    X(117, "E_RE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_RE, "J", 0, RANGE_ANY, DEP_ST(ST_ERE), 0, "Energy dissipated in the electrode resistance, int R_E i_B^2 dt") \
    X(118, "E_RL", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, E_RL, "J", 0, RANGE_ANY, DEP_ST(ST_ERL), 0, "Energy dissipated by leakage, int V_DE^2 / R_L dt") \
    X(119, "W_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, W_em, "J", 0, RANGE_ANY, DEP_ST(ST_WEM), 0, "Electrical energy turned into mechanical work, -int F_em v dt") \
    X(120, "U_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, U_s, "J", 0, RANGE_ANY, DEP_X, 0, "Energy stored in the frame's joint springs (eq. 33); 0 without frame") \
    X(121, "theta_c", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, theta_c, "rad", 0, RANGE_ANY, DEP_X, 0, "Crank angle of the slider-crank (eq. 26); 0 without frame") \
    X(122, "theta_r", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, theta_r, "rad", 0, RANGE_ANY, DEP_X, 0, "Connecting-rod angle (eq. 26); 0 without frame") \
    \
    X(131, "solver.steps", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, steps, "", 0, RANGE_ANY, DEP_NONE, 0, "CVODE internal steps since initialisation") \
    X(132, "solver.rhs_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, rhs_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Right-hand-side evaluations since initialisation") \
    X(133, "solver.jac_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, jac_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Jacobian evaluations since initialisation") \
    X(134, "solver.restarts", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, restarts, "", 0, RANGE_ANY, DEP_NONE, 0, "Solver (re)initialisations since initialisation, one per input discontinuity or state restore") \
    \
    X(141, "state.u", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_U, "C", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: the charge deficit q - k C_DE(x) V_ref, k = R_L / (R_E + R_L), V_ref the source voltage at the last event (Model Exchange) or at the start of the step (Co-Simulation)") \
    X(142, "state.h1", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H1, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 1, sigma_21 - c1 sigma_e (eqs. 19-22)") \
    X(143, "state.h2", REAL, LOCAL, CONTINUOUS, CALCULATED, STATE, ST_H2, "Pa", 0, RANGE_ANY, DEP_NONE, 0, "Continuous state: Prony history stress of branch 2, sigma_22 - c2 sigma_e (eqs. 19-22)") \
    X(151, "der(state.u)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_U, "A", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_V | DEP_U, 141, "Rate of the charge deficit (eq. 4 in deficit form)") \
    X(152, "der(state.h1)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H1, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H1), 142, "Rate of the branch-1 history, -nu1 (c1 sigma_e + h1)") \
    X(153, "der(state.h2)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_H2, "Pa/s", 0, RANGE_ANY, DEP_X | DEP_ST(ST_H2), 143, "Rate of the branch-2 history, -nu2 (c2 sigma_e + h2)") \
    X(154, "der(E_B)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_EB, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 116, "Power from the source, V_B i_B") \
    X(155, "der(E_RE)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_ERE, "W", 0, RANGE_ANY, DEP_V_B | DEP_X | DEP_U, 117, "Power lost in the electrodes, R_E i_B^2") \
    X(156, "der(E_RL)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_ERL, "W", 0, RANGE_ANY, DEP_X | DEP_U, 118, "Power lost by leakage, V_DE^2 / R_L") \
    X(157, "der(W_em)", REAL, LOCAL, CONTINUOUS, CALCULATED, DERIVATIVE, ST_WEM, "W", 0, RANGE_ANY, DEP_X | DEP_V | DEP_U, 119, "Electrical power turned into mechanical work, -F_em v") \
    \
    X(201, "film.x_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, film.x_ref, "m", 0.005, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film length x'") \
    X(202, "film.y_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, film.y_ref, "m", 0.0333, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film width y'") \
    X(203, "film.z_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, film.z_ref, "m", 0.0005, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film thickness z'") \
    X(204, "film.lambda_p", REAL, PARAMETER, FIXED, EXACT, MODEL, film.lambda_p, "1", 3.0, RANGE_AT_LEAST_ONE, DEP_NONE, 0, "Width prestretch lambda_p") \
    X(205, "film.eps_r", REAL, PARAMETER, FIXED, EXACT, MODEL, film.eps_r, "1", 4.5, RANGE_AT_LEAST_ONE, DEP_NONE, 0, "Relative permittivity of the film") \
    X(206, "film.m_eq", REAL, PARAMETER, FIXED, EXACT, MODEL, film.m_eq, "kg", 2.66e-05, RANGE_POSITIVE, DEP_NONE, 0, "Equivalent moving film mass m_EAF (eq. 30)") \
    X(207, "film.E_breakdown", REAL, PARAMETER, FIXED, EXACT, MODEL, film.E_breakdown, "V/m", 300000000.0, RANGE_POSITIVE, DEP_NONE, 0, "Breakdown field (warning threshold)") \
    X(208, "film.relaxed_at_start", BOOLEAN, PARAMETER, FIXED, EXACT, MODEL, film.relaxed_at_start, "", 1, RANGE_BOOLEAN, DEP_NONE, 0, "true: the film has rested at the initial x for ever; false: stretched to it the instant before") \
    X(211, "elec.R_E", REAL, PARAMETER, FIXED, EXACT, MODEL, elec.R_E, "Ohm", 100000.0, RANGE_POSITIVE, DEP_NONE, 0, "Electrode resistance, in series with the film") \
    X(212, "elec.R_L", REAL, PARAMETER, FIXED, EXACT, MODEL, elec.R_L, "Ohm", 200000000000.0, RANGE_POSITIVE, DEP_NONE, 0, "Leakage resistance, across the film") \
    X(221, "ogden.mu1", REAL, PARAMETER, FIXED, EXACT, MODEL, ogden.mu1, "Pa", 315700.0, RANGE_ANY, DEP_NONE, 0, "Ogden modulus mu_1 (eq. 13)") \
    X(222, "ogden.alpha1", REAL, PARAMETER, FIXED, EXACT, MODEL, ogden.alpha1, "1", 1.7, RANGE_ANY, DEP_NONE, 0, "Ogden exponent alpha_1 (eq. 13)") \
    X(223, "ogden.mu2", REAL, PARAMETER, FIXED, EXACT, MODEL, ogden.mu2, "Pa", 2.903, RANGE_ANY, DEP_NONE, 0, "Ogden modulus mu_2 (eq. 13)") \
    X(224, "ogden.alpha2", REAL, PARAMETER, FIXED, EXACT, MODEL, ogden.alpha2, "1", 6.07, RANGE_ANY, DEP_NONE, 0, "Ogden exponent alpha_2 (eq. 13)") \
    X(231, "prony.c1", REAL, PARAMETER, FIXED, EXACT, MODEL, prony.c1, "1", 0.468, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_1 (eq. 14)") \
    X(232, "prony.nu1", REAL, PARAMETER, FIXED, EXACT, MODEL, prony.nu1, "1/s", 2.08, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_1 (eq. 14)") \
    X(233, "prony.c2", REAL, PARAMETER, FIXED, EXACT, MODEL, prony.c2, "1", 0.102, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_2 (eq. 14)") \
    X(234, "prony.nu2", REAL, PARAMETER, FIXED, EXACT, MODEL, prony.nu2, "1/s", 0.177, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_2 (eq. 14)") \
    X(241, "frame.enabled", BOOLEAN, PARAMETER, FIXED, EXACT, MODEL, frame.enabled, "", 1, RANGE_BOOLEAN, DEP_NONE, 0, "false: the film specimen alone, F_s = 0") \
    X(242, "frame.r_c", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.r_c, "m", 0.05292, RANGE_POSITIVE, DEP_NONE, 0, "Crank length") \
    X(243, "frame.r_r", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.r_r, "m", 0.06, RANGE_POSITIVE, DEP_NONE, 0, "Connecting-rod length") \
    X(244, "frame.r_s0", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.r_s0, "m", 0.1119, RANGE_POSITIVE, DEP_NONE, 0, "Slider position where the joints are undeflected") \
    X(245, "frame.K1", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.K1, "N.m/rad", 0.06568, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the crank-ground joint (eq. 33)") \
    X(246, "frame.K2", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.K2, "N.m/rad", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the crank-rod joint (eq. 33)") \
    X(247, "frame.K3", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.K3, "N.m/rad", 0.1705, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the rod-slider joint (eq. 33)") \
    X(248, "frame.m_s", REAL, PARAMETER, FIXED, EXACT, MODEL, frame.m_s, "kg", 0.01, RANGE_POSITIVE, DEP_NONE, 0, "Slider (platform) mass (eq. 30)") \
    X(251, "g", REAL, PARAMETER, FIXED, EXACT, MODEL, g, "m/s2", 0.0, RANGE_ANY, DEP_NONE, 0, "Gravity along x, entering as (m_s + m_eq)(a + g) (eq. 30); 0 neglects it") \
    \
    X(301, "solver.max_steps", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_steps, "", 100000, RANGE_COUNT, DEP_NONE, 0, "Most CVODE steps within one fmi2DoStep") \
    X(302, "solver.max_order", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_order, "", 5, RANGE_BDF_ORDER, DEP_NONE, 0, "Highest BDF order (1 to 5)") \
    X(303, "solver.h_max", REAL, PARAMETER, FIXED, EXACT, SOLVER, h_max, "s", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Largest internal step; 0 = no limit") \
    X(304, "solver.max_err_test_fails", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_err_test_fails, "", 7, RANGE_COUNT, DEP_NONE, 0, "Most error-test failures within one internal step")

#define MODEL_UNITS(U) \
    U("1", 0, 0, 0, 0, 0) \
    U("m", 0, 1, 0, 0, 0) \
    U("s", 0, 0, 1, 0, 0) \
    U("kg", 1, 0, 0, 0, 0) \
    U("m/s", 0, 1, -1, 0, 0) \
    U("m/s2", 0, 1, -2, 0, 0) \
    U("1/s", 0, 0, -1, 0, 0) \
    U("N", 1, 1, -2, 0, 0) \
    U("Pa", 1, -1, -2, 0, 0) \
    U("Pa/s", 1, -1, -3, 0, 0) \
    U("N.m/rad", 1, 2, -2, 0, -1) \
    U("rad", 0, 0, 0, 0, 1) \
    U("V", 1, 2, -3, -1, 0) \
    U("A", 0, 0, 0, 1, 0) \
    U("C", 0, 0, 1, 1, 0) \
    U("F", -1, -2, 4, 2, 0) \
    U("Ohm", 1, 2, -3, -2, 0) \
    U("V/m", 1, 1, -3, -1, 0) \
    U("J", 1, 2, -2, 0, 0) \
    U("W", 1, 2, -3, 0, 0)

#endif
