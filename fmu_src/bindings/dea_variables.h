/* The rows the FMUs on the film share: the outputs of the film and the
 * frame (value references 101-122) and their parameters (2xx), for the
 * variable tables of the bindings (var_table.h), and the units.  F(field)
 * says where a field lives in the binding's structs; DEPS_<output>, below,
 * what the output depends on in the binding's own inputs and states. */
#ifndef DEA_VARIABLES_H
#define DEA_VARIABLES_H

/* What each film output depends on, once for every model that has the film:
 * in the binding's DEP_V_B, DEP_X, DEP_A (inputs, or states and what moves
 * them), DEP_U (the charge), DEP_H (the histories) and DEP_ENERGY(EB | ERE |
 * ERL | WEM) (the energy integrals' states). */
#define DEPS_F_a (DEP_X | DEP_A | DEP_U | DEP_H)
#define DEPS_F_f (DEP_X | DEP_U | DEP_H)
#define DEPS_F_ve (DEP_X | DEP_H)
#define DEPS_F_em (DEP_X | DEP_U)
#define DEPS_F_s (DEP_X | DEP_A)
#define DEPS_q DEP_U /* the charge is a state: no input moves it instantly */
#define DEPS_V_DE (DEP_X | DEP_U)
#define DEPS_i_B (DEP_V_B | DEP_X | DEP_U)
#define DEPS_C_DE (DEP_X)
#define DEPS_lambda (DEP_X)
#define DEPS_E_field (DEP_X | DEP_U)
#define DEPS_z (DEP_X)
#define DEPS_sigma_ve (DEP_X | DEP_H)
#define DEPS_P_B (DEP_V_B | DEP_X | DEP_U)
#define DEPS_W_es (DEP_X | DEP_U)
#define DEPS_E_B (DEP_ENERGY(EB))
#define DEPS_E_RE (DEP_ENERGY(ERE))
#define DEPS_E_RL (DEP_ENERGY(ERL))
#define DEPS_W_em (DEP_ENERGY(WEM))
#define DEPS_U_s (DEP_X)
#define DEPS_theta_c (DEP_X)
#define DEPS_theta_r (DEP_X)

#define DEA_OUTPUT_ROWS(X, F) \
    X(101, "F_a", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(F_a), "N", 0, RANGE_ANY, DEPS_F_a, 0, "Available thrust F_f + F_s, the force the user supplies at the platform") \
    X(102, "F_f", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(F_f), "N", 0, RANGE_ANY, DEPS_F_f, 0, "Film force F_ve + F_em (eq. 5)") \
    X(103, "F_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(F_ve), "N", 0, RANGE_ANY, DEPS_F_ve, 0, "Viscoelastic film force (eq. 23)") \
    X(104, "F_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(F_em), "N", 0, RANGE_ANY, DEPS_F_em, 0, "Maxwell force (eq. 7), negative") \
    X(105, "F_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(F_s), "N", 0, RANGE_ANY, DEPS_F_s, 0, "Frame force incl. platform inertia and gravity (eq. 38); 0 without frame") \
    X(106, "q", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(q), "C", 0, RANGE_ANY, DEPS_q, 0, "Charge on the electrodes (eq. 4)") \
    X(107, "V_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(V_DE), "V", 0, RANGE_ANY, DEPS_V_DE, 0, "Voltage across the film, q / C_DE") \
    X(108, "i_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(i_B), "A", 0, RANGE_ANY, DEPS_i_B, 0, "Current drawn from the source, (V_B - V_DE) / R_E") \
    X(109, "C_DE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(C_DE), "F", 0, RANGE_ANY, DEPS_C_DE, 0, "Film capacitance (eq. 2)") \
    X(110, "lambda", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(lambda), "1", 0, RANGE_ANY, DEPS_lambda, 0, "Stretch x / x_ref (eq. 1)") \
    X(111, "E_field", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(E_field), "V/m", 0, RANGE_ANY, DEPS_E_field, 0, "Electric field V_DE / z in the film") \
    X(112, "z", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(z), "m", 0, RANGE_ANY, DEPS_z, 0, "Film thickness z'/(lambda lambda_p) (eq. 1)") \
    X(113, "sigma_ve", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(sigma_ve), "Pa", 0, RANGE_ANY, DEPS_sigma_ve, 0, "Viscoelastic Cauchy stress in x (eqs. 19-21)") \
    X(114, "P_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(P_B), "W", 0, RANGE_ANY, DEPS_P_B, 0, "Power delivered by the source, V_B i_B") \
    X(115, "W_es", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(W_es), "J", 0, RANGE_ANY, DEPS_W_es, 0, "Electrostatic energy stored in the film, q^2 / (2 C_DE)") \
    X(116, "E_B", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(E_B), "J", 0, RANGE_ANY, DEPS_E_B, 0, "Energy delivered by the source since initialisation, int V_B i_B dt") \
    X(117, "E_RE", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(E_RE), "J", 0, RANGE_ANY, DEPS_E_RE, 0, "Energy dissipated in the electrode resistance, int R_E i_B^2 dt") \
    X(118, "E_RL", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(E_RL), "J", 0, RANGE_ANY, DEPS_E_RL, 0, "Energy dissipated by leakage, int V_DE^2 / R_L dt") \
    X(119, "W_em", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(W_em), "J", 0, RANGE_ANY, DEPS_W_em, 0, "Electrical energy turned into mechanical work, -int F_em v dt") \
    X(120, "U_s", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(U_s), "J", 0, RANGE_ANY, DEPS_U_s, 0, "Energy stored in the frame's joint springs (eq. 33); 0 without frame") \
    X(121, "theta_c", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(theta_c), "rad", 0, RANGE_ANY, DEPS_theta_c, 0, "Crank angle of the slider-crank (eq. 26); 0 without frame") \
    X(122, "theta_r", REAL, OUTPUT, CONTINUOUS, CALCULATED, MODEL, F(theta_r), "rad", 0, RANGE_ANY, DEPS_theta_r, 0, "Connecting-rod angle (eq. 26); 0 without frame")

#define DEA_PARAMETER_ROWS(X, F) \
    X(201, "film.x_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.x_ref), "m", 0.005, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film length x'") \
    X(202, "film.y_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.y_ref), "m", 0.0333, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film width y'") \
    X(203, "film.z_ref", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.z_ref), "m", 0.0005, RANGE_POSITIVE, DEP_NONE, 0, "Unstretched film thickness z'") \
    X(204, "film.lambda_p", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.lambda_p), "1", 3.0, RANGE_AT_LEAST_ONE, DEP_NONE, 0, "Width prestretch lambda_p") \
    X(205, "film.eps_r", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.eps_r), "1", 4.5, RANGE_AT_LEAST_ONE, DEP_NONE, 0, "Relative permittivity of the film") \
    X(206, "film.m_eq", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.m_eq), "kg", 2.66e-05, RANGE_POSITIVE, DEP_NONE, 0, "Equivalent moving film mass m_EAF (eq. 30)") \
    X(207, "film.E_breakdown", REAL, PARAMETER, FIXED, EXACT, MODEL, F(film.E_breakdown), "V/m", 300000000.0, RANGE_POSITIVE, DEP_NONE, 0, "Breakdown field (warning threshold)") \
    X(208, "film.relaxed_at_start", BOOLEAN, PARAMETER, FIXED, EXACT, MODEL, F(film.relaxed_at_start), "", 1, RANGE_BOOLEAN, DEP_NONE, 0, "true: the film has rested at the initial x for ever; false: stretched to it the instant before") \
    X(209, "film.deformation", INTEGER, PARAMETER, FIXED, EXACT, MODEL, F(film.deformation), "", 0, RANGE_DEFORMATION, DEP_NONE, 0, "How the film deforms as x stretches it: 0 pure shear (the seed's film, width held at lambda_p), 1 uniaxial, 2 equibiaxial (a material test specimen; film.lambda_p = 1, frame off)") \
    X(210, "film.slack", BOOLEAN, PARAMETER, FIXED, EXACT, MODEL, F(film.slack), "", 0, RANGE_BOOLEAN, DEP_NONE, 0, "true: a membrane that carries no compression (a test specimen): F_f = max(0, F_ve + F_em), the histories going on as though it were flat; false: F_f = F_ve + F_em (the contract's warning when it is <= 0)") \
    X(211, "elec.R_E", REAL, PARAMETER, FIXED, EXACT, MODEL, F(elec.R_E), "Ohm", 100000.0, RANGE_POSITIVE, DEP_NONE, 0, "Electrode resistance, in series with the film") \
    X(212, "elec.R_L", REAL, PARAMETER, FIXED, EXACT, MODEL, F(elec.R_L), "Ohm", 200000000000.0, RANGE_POSITIVE, DEP_NONE, 0, "Leakage resistance, across the film") \
    X(221, "ogden.mu1", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.mu1), "Pa", 315700.0, RANGE_ANY, DEP_NONE, 0, "Ogden modulus mu_1 (eq. 13)") \
    X(222, "ogden.alpha1", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.alpha1), "1", 1.7, RANGE_ANY, DEP_NONE, 0, "Ogden exponent alpha_1 (eq. 13)") \
    X(223, "ogden.mu2", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.mu2), "Pa", 2.903, RANGE_ANY, DEP_NONE, 0, "Ogden modulus mu_2 (eq. 13)") \
    X(224, "ogden.alpha2", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.alpha2), "1", 6.07, RANGE_ANY, DEP_NONE, 0, "Ogden exponent alpha_2 (eq. 13)") \
    X(225, "ogden.mu3", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.mu3), "Pa", 0.0, RANGE_ANY, DEP_NONE, 0, "Ogden modulus mu_3 of an optional third term (eq. 13); 0: the seed's two terms, at no cost") \
    X(226, "ogden.alpha3", REAL, PARAMETER, FIXED, EXACT, MODEL, F(ogden.alpha3), "1", 2.0, RANGE_ANY, DEP_NONE, 0, "Ogden exponent alpha_3 of the optional third term (eq. 13)") \
    X(231, "prony.c1", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.c1), "1", 0.468, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_1 (eq. 14)") \
    X(232, "prony.nu1", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.nu1), "1/s", 2.08, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_1 (eq. 14)") \
    X(233, "prony.c2", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.c2), "1", 0.102, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_2 (eq. 14)") \
    X(234, "prony.nu2", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.nu2), "1/s", 0.177, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_2 (eq. 14)") \
    X(235, "prony.c3", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.c3), "1", 0.0, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_3 of an optional third branch (eq. 14); 0: the seed's two branches, at no cost") \
    X(236, "prony.nu3", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.nu3), "1/s", 1.0, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_3 of the optional third branch (eq. 14)") \
    X(237, "prony.c4", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.c4), "1", 0.0, RANGE_FRACTION, DEP_NONE, 0, "Prony coefficient c_4 of an optional fourth branch (eq. 14); 0: none") \
    X(238, "prony.nu4", REAL, PARAMETER, FIXED, EXACT, MODEL, F(prony.nu4), "1/s", 1.0, RANGE_POSITIVE, DEP_NONE, 0, "Prony rate nu_4 of the optional fourth branch (eq. 14)") \
    X(241, "frame.enabled", BOOLEAN, PARAMETER, FIXED, EXACT, MODEL, F(frame.enabled), "", 1, RANGE_BOOLEAN, DEP_NONE, 0, "false: the film specimen alone, F_s = 0") \
    X(242, "frame.r_c", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.r_c), "m", 0.05292, RANGE_POSITIVE, DEP_NONE, 0, "Crank length") \
    X(243, "frame.r_r", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.r_r), "m", 0.06, RANGE_POSITIVE, DEP_NONE, 0, "Connecting-rod length") \
    X(244, "frame.r_s0", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.r_s0), "m", 0.1119, RANGE_POSITIVE, DEP_NONE, 0, "Slider position where the joints are undeflected") \
    X(245, "frame.K1", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.K1), "N.m/rad", 0.06568, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the crank-ground joint (eq. 33)") \
    X(246, "frame.K2", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.K2), "N.m/rad", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the crank-rod joint (eq. 33)") \
    X(247, "frame.K3", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.K3), "N.m/rad", 0.1705, RANGE_NONNEGATIVE, DEP_NONE, 0, "Stiffness of the rod-slider joint (eq. 33)") \
    X(248, "frame.m_s", REAL, PARAMETER, FIXED, EXACT, MODEL, F(frame.m_s), "kg", 0.01, RANGE_POSITIVE, DEP_NONE, 0, "Slider (platform) mass (eq. 30)") \
    X(251, "g", REAL, PARAMETER, FIXED, EXACT, MODEL, F(g), "m/s2", 0.0, RANGE_ANY, DEP_NONE, 0, "Gravity along x, entering as (m_s + m_eq)(a + g) (eq. 30); 0 neglects it")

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
