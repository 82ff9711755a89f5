/* The one table of every FMU variable.  The value references, the FMI
 * layer's get/set dispatch, the parameter range checks and modelDescription.xml
 * (written by gen_model_description.c) all follow from it.
 *
 * X(vr, name, type, causality, variability, initial, binding, unit, start, range, dep, description)
 *   type       REAL | INTEGER | BOOLEAN
 *   causality  INPUT | OUTPUT | PARAMETER
 *   binding    the member of DeaInputs, DeaOutputs or DeaParams (by causality)
 *   start      start value (ignored for outputs, which are calculated)
 *   range      DeaRange of a parameter, checked when it is set and at initialisation
 *   dep        inputs an output depends on at the same instant (DEP_* bits)
 */
#ifndef MODEL_VARIABLES_H
#define MODEL_VARIABLES_H

#include "dea_model.h"

#define DEP_NONE 0
#define DEP_V_B 1
#define DEP_X 2
#define DEP_V 4
#define DEP_A 8

/* The DefaultExperiment, and the tolerance used when fmi2SetupExperiment
 * gives none. */
#define DEA_DEFAULT_START 0.0
#define DEA_DEFAULT_STOP 60.0
#define DEA_DEFAULT_STEP 0.001
#define DEA_DEFAULT_TOLERANCE 1e-6

/* Value references of the four inputs, used by name in the FMI layer. */
#define VR_V_B 1
#define VR_X 2
#define VR_V 3
#define VR_A 4

#define DEA_VARIABLES(X) \
    X(VR_V_B, "V_B", REAL, INPUT, CONTINUOUS, EXACT, V_B, "V", 0.0, RANGE_ANY, DEP_NONE, "Voltage of the ideal HV source") \
    X(VR_X, "x", REAL, INPUT, CONTINUOUS, EXACT, x, "m", 0.014, RANGE_ANY, DEP_NONE, "Actuator length = film length = slider position r_s, imposed; within a step x + v*tau + a*tau^2/2") \
    X(VR_V, "v", REAL, INPUT, CONTINUOUS, EXACT, v, "m/s", 0.0, RANGE_ANY, DEP_NONE, "Platform velocity dx/dt at the start of the step") \
    X(VR_A, "a", REAL, INPUT, CONTINUOUS, EXACT, a, "m/s2", 0.0, RANGE_ANY, DEP_NONE, "Platform acceleration d2x/dt2, held over the step") \
    \
    X(101, "F_a", REAL, OUTPUT, CONTINUOUS, CALCULATED, F_a, "N", 0, RANGE_ANY, DEP_X | DEP_A, "Available thrust F_f + F_s, the force the user supplies at the platform") \
    X(102, "F_f", REAL, OUTPUT, CONTINUOUS, CALCULATED, F_f, "N", 0, RANGE_ANY, DEP_X, "Film force F_ve + F_em (eq. 5)") \
    X(103, "F_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, F_ve, "N", 0, RANGE_ANY, DEP_X, "Viscoelastic film force (eq. 23)") \
    X(104, "F_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, F_em, "N", 0, RANGE_ANY, DEP_X, "Maxwell force (eq. 7), negative") \
    X(105, "F_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, F_s, "N", 0, RANGE_ANY, DEP_X | DEP_A, "Frame force incl. platform inertia and gravity (eq. 38); 0 without frame") \
    X(106, "q", REAL, OUTPUT, CONTINUOUS, CALCULATED, q, "C", 0, RANGE_ANY, DEP_NONE, "Charge on the electrodes (eq. 4)") \
    X(107, "V_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, V_DE, "V", 0, RANGE_ANY, DEP_X, "Voltage across the film, q / C_DE") \
    X(108, "i_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, i_B, "A", 0, RANGE_ANY, DEP_V_B | DEP_X, "Current drawn from the source, (V_B - V_DE) / R_E") \
    X(109, "C_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, C_DE, "F", 0, RANGE_ANY, DEP_X, "Film capacitance (eq. 2)") \
    X(110, "lambda", REAL, OUTPUT, CONTINUOUS, CALCULATED, lambda, "1", 0, RANGE_ANY, DEP_X, "Stretch x / x_ref (eq. 1)") \
    X(111, "E_field", REAL, OUTPUT, CONTINUOUS, CALCULATED, E_field, "V/m", 0, RANGE_ANY, DEP_X, "Electric field V_DE / z in the film") \
    X(112, "z", REAL, OUTPUT, CONTINUOUS, CALCULATED, z, "m", 0, RANGE_ANY, DEP_X, "Film thickness z'/(lambda lambda_p) (eq. 1)") \
    X(113, "sigma_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, sigma_ve, "Pa", 0, RANGE_ANY, DEP_X, "Viscoelastic Cauchy stress in x (eqs. 19-21)") \
    X(114, "P_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, P_B, "W", 0, RANGE_ANY, DEP_V_B | DEP_X, "Power delivered by the source, V_B i_B") \
    X(115, "W_es", REAL, OUTPUT, CONTINUOUS, CALCULATED, W_es, "J", 0, RANGE_ANY, DEP_X, "Electrostatic energy stored in the film, q^2 / (2 C_DE)") \
    X(116, "E_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, E_B, "J", 0, RANGE_ANY, DEP_NONE, "Energy delivered by the source since initialisation, int V_B i_B dt") \
    X(117, "E_RE", REAL, OUTPUT, CONTINUOUS, CALCULATED, E_RE, "J", 0, RANGE_ANY, DEP_NONE, "Energy dissipated in the electrode resistance, int R_E i_B^2 dt") \
    X(118, "E_RL", REAL, OUTPUT, CONTINUOUS, CALCULATED, E_RL, "J", 0, RANGE_ANY, DEP_NONE, "Energy dissipated by leakage, int V_DE^2 / R_L dt") \
    X(119, "W_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, W_em, "J", 0, RANGE_ANY, DEP_NONE, "Electrical energy turned into mechanical work, -int F_em v dt") \
    X(120, "U_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, U_s, "J", 0, RANGE_ANY, DEP_X, "Energy stored in the frame's joint springs (eq. 33); 0 without frame") \
    X(121, "theta_c", REAL, OUTPUT, CONTINUOUS, CALCULATED, theta_c, "rad", 0, RANGE_ANY, DEP_X, "Crank angle of the slider-crank (eq. 26); 0 without frame") \
    X(122, "theta_r", REAL, OUTPUT, CONTINUOUS, CALCULATED, theta_r, "rad", 0, RANGE_ANY, DEP_X, "Connecting-rod angle (eq. 26); 0 without frame") \
    X(131, "solver.steps", INTEGER, OUTPUT, DISCRETE, CALCULATED, solver_steps, "", 0, RANGE_ANY, DEP_NONE, "CVODE internal steps since initialisation") \
    X(132, "solver.rhs_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, solver_rhs_evals, "", 0, RANGE_ANY, DEP_NONE, "Right-hand-side evaluations since initialisation") \
    X(133, "solver.jac_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, solver_jac_evals, "", 0, RANGE_ANY, DEP_NONE, "Jacobian evaluations since initialisation") \
    X(134, "solver.restarts", INTEGER, OUTPUT, DISCRETE, CALCULATED, solver_restarts, "", 0, RANGE_ANY, DEP_NONE, "Solver (re)initialisations since initialisation, one per input discontinuity or state restore") \
    \
    X(201, "film.x_ref", REAL, PARAMETER, FIXED, EXACT, film.x_ref, "m", 0.005, RANGE_POSITIVE, DEP_NONE, "Unstretched film length x'") \
    X(202, "film.y_ref", REAL, PARAMETER, FIXED, EXACT, film.y_ref, "m", 0.0333, RANGE_POSITIVE, DEP_NONE, "Unstretched film width y'") \
    X(203, "film.z_ref", REAL, PARAMETER, FIXED, EXACT, film.z_ref, "m", 0.0005, RANGE_POSITIVE, DEP_NONE, "Unstretched film thickness z'") \
    X(204, "film.lambda_p", REAL, PARAMETER, FIXED, EXACT, film.lambda_p, "1", 3.0, RANGE_AT_LEAST_ONE, DEP_NONE, "Width prestretch lambda_p") \
    X(205, "film.eps_r", REAL, PARAMETER, FIXED, EXACT, film.eps_r, "1", 4.5, RANGE_AT_LEAST_ONE, DEP_NONE, "Relative permittivity of the film") \
    X(206, "film.m_eq", REAL, PARAMETER, FIXED, EXACT, film.m_eq, "kg", 2.66e-05, RANGE_POSITIVE, DEP_NONE, "Equivalent moving film mass m_EAF (eq. 30)") \
    X(207, "film.E_breakdown", REAL, PARAMETER, FIXED, EXACT, film.E_breakdown, "V/m", 300000000.0, RANGE_POSITIVE, DEP_NONE, "Breakdown field (warning threshold)") \
    X(208, "film.relaxed_at_start", BOOLEAN, PARAMETER, FIXED, EXACT, film.relaxed_at_start, "", 1, RANGE_BOOLEAN, DEP_NONE, "true: the film has rested at the initial x for ever; false: stretched to it the instant before") \
    X(211, "elec.R_E", REAL, PARAMETER, FIXED, EXACT, elec.R_E, "Ohm", 100000.0, RANGE_POSITIVE, DEP_NONE, "Electrode resistance, in series with the film") \
    X(212, "elec.R_L", REAL, PARAMETER, FIXED, EXACT, elec.R_L, "Ohm", 200000000000.0, RANGE_POSITIVE, DEP_NONE, "Leakage resistance, across the film") \
    X(221, "ogden.mu1", REAL, PARAMETER, FIXED, EXACT, ogden.mu1, "Pa", 315700.0, RANGE_ANY, DEP_NONE, "Ogden modulus mu_1 (eq. 13)") \
    X(222, "ogden.alpha1", REAL, PARAMETER, FIXED, EXACT, ogden.alpha1, "1", 1.7, RANGE_ANY, DEP_NONE, "Ogden exponent alpha_1 (eq. 13)") \
    X(223, "ogden.mu2", REAL, PARAMETER, FIXED, EXACT, ogden.mu2, "Pa", 2.903, RANGE_ANY, DEP_NONE, "Ogden modulus mu_2 (eq. 13)") \
    X(224, "ogden.alpha2", REAL, PARAMETER, FIXED, EXACT, ogden.alpha2, "1", 6.07, RANGE_ANY, DEP_NONE, "Ogden exponent alpha_2 (eq. 13)") \
    X(231, "prony.c1", REAL, PARAMETER, FIXED, EXACT, prony.c1, "1", 0.468, RANGE_FRACTION, DEP_NONE, "Prony coefficient c_1 (eq. 14)") \
    X(232, "prony.nu1", REAL, PARAMETER, FIXED, EXACT, prony.nu1, "1/s", 2.08, RANGE_POSITIVE, DEP_NONE, "Prony rate nu_1 (eq. 14)") \
    X(233, "prony.c2", REAL, PARAMETER, FIXED, EXACT, prony.c2, "1", 0.102, RANGE_FRACTION, DEP_NONE, "Prony coefficient c_2 (eq. 14)") \
    X(234, "prony.nu2", REAL, PARAMETER, FIXED, EXACT, prony.nu2, "1/s", 0.177, RANGE_POSITIVE, DEP_NONE, "Prony rate nu_2 (eq. 14)") \
    X(241, "frame.enabled", BOOLEAN, PARAMETER, FIXED, EXACT, frame.enabled, "", 1, RANGE_BOOLEAN, DEP_NONE, "false: the film specimen alone, F_s = 0") \
    X(242, "frame.r_c", REAL, PARAMETER, FIXED, EXACT, frame.r_c, "m", 0.05292, RANGE_POSITIVE, DEP_NONE, "Crank length") \
    X(243, "frame.r_r", REAL, PARAMETER, FIXED, EXACT, frame.r_r, "m", 0.06, RANGE_POSITIVE, DEP_NONE, "Connecting-rod length") \
    X(244, "frame.r_s0", REAL, PARAMETER, FIXED, EXACT, frame.r_s0, "m", 0.1119, RANGE_POSITIVE, DEP_NONE, "Slider position where the joints are undeflected") \
    X(245, "frame.K1", REAL, PARAMETER, FIXED, EXACT, frame.K1, "N.m/rad", 0.06568, RANGE_NONNEGATIVE, DEP_NONE, "Stiffness of the crank-ground joint (eq. 33)") \
    X(246, "frame.K2", REAL, PARAMETER, FIXED, EXACT, frame.K2, "N.m/rad", 0.0, RANGE_NONNEGATIVE, DEP_NONE, "Stiffness of the crank-rod joint (eq. 33)") \
    X(247, "frame.K3", REAL, PARAMETER, FIXED, EXACT, frame.K3, "N.m/rad", 0.1705, RANGE_NONNEGATIVE, DEP_NONE, "Stiffness of the rod-slider joint (eq. 33)") \
    X(248, "frame.m_s", REAL, PARAMETER, FIXED, EXACT, frame.m_s, "kg", 0.01, RANGE_POSITIVE, DEP_NONE, "Slider (platform) mass (eq. 30)") \
    X(251, "g", REAL, PARAMETER, FIXED, EXACT, g, "m/s2", 0.0, RANGE_ANY, DEP_NONE, "Gravity along x, entering as (m_s + m_eq)(a + g) (eq. 30); 0 neglects it") \
    X(301, "solver.max_steps", INTEGER, PARAMETER, FIXED, EXACT, solver.max_steps, "", 100000, RANGE_COUNT, DEP_NONE, "Most CVODE steps within one fmi2DoStep") \
    X(302, "solver.max_order", INTEGER, PARAMETER, FIXED, EXACT, solver.max_order, "", 5, RANGE_BDF_ORDER, DEP_NONE, "Highest BDF order (1 to 5)") \
    X(303, "solver.h_max", REAL, PARAMETER, FIXED, EXACT, solver.h_max, "s", 0.0, RANGE_NONNEGATIVE, DEP_NONE, "Largest internal step; 0 = no limit") \
    X(304, "solver.max_err_test_fails", INTEGER, PARAMETER, FIXED, EXACT, solver.max_err_test_fails, "", 7, RANGE_COUNT, DEP_NONE, "Most error-test failures within one internal step") \
    X(305, "solver.max_conv_fails", INTEGER, PARAMETER, FIXED, EXACT, solver.max_conv_fails, "", 10, RANGE_COUNT, DEP_NONE, "Most nonlinear convergence failures within one internal step")

/* Units of the table: name, then SI exponents kg, m, s, A, rad. */
#define DEA_UNITS(U) \
    U("1", 0, 0, 0, 0, 0) \
    U("m", 0, 1, 0, 0, 0) \
    U("s", 0, 0, 1, 0, 0) \
    U("kg", 1, 0, 0, 0, 0) \
    U("m/s", 0, 1, -1, 0, 0) \
    U("m/s2", 0, 1, -2, 0, 0) \
    U("1/s", 0, 0, -1, 0, 0) \
    U("N", 1, 1, -2, 0, 0) \
    U("Pa", 1, -1, -2, 0, 0) \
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

/* Descriptor of one variable, as the FMI layer and the generator see it. */
typedef enum { VT_REAL, VT_INTEGER, VT_BOOLEAN } VarType;
typedef enum { VC_INPUT, VC_OUTPUT, VC_PARAMETER } VarCausality;

typedef struct {
    unsigned vr;
    const char *name;
    VarType type;
    VarCausality causality;
    size_t offset; /* into DeaInputs, DeaOutputs or DeaParams by causality */
    const char *unit;
    double start;
    DeaRange range;
    unsigned dep;
    const char *description;
} VarInfo;

#define DEA_VT_REAL VT_REAL
#define DEA_VT_INTEGER VT_INTEGER
#define DEA_VT_BOOLEAN VT_BOOLEAN
#define DEA_VC_INPUT VC_INPUT
#define DEA_VC_OUTPUT VC_OUTPUT
#define DEA_VC_PARAMETER VC_PARAMETER
#define DEA_STRUCT_INPUT DeaInputs
#define DEA_STRUCT_OUTPUT DeaOutputs
#define DEA_STRUCT_PARAMETER DeaParams

#define DEA_VAR_INFO(vr, name, type, caus, variab, init, field, unit, start, range, dep, desc) \
    {vr, name, DEA_VT_##type, DEA_VC_##caus, offsetof(DEA_STRUCT_##caus, field), unit, start, range, dep, desc},

static const VarInfo DEA_VAR_TABLE[] = {DEA_VARIABLES(DEA_VAR_INFO)};
#define DEA_NVARS (sizeof DEA_VAR_TABLE / sizeof DEA_VAR_TABLE[0])

#endif
