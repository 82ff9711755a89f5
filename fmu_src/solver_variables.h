/* The rows of the instance's own variables, the same in every FMU on the
 * instance core (var_table.h): the solver's counters and settings. */
#ifndef SOLVER_VARIABLES_H
#define SOLVER_VARIABLES_H

/* Counters (131-134) and settings (301-304). */
#define SOLVER_COUNTER_ROWS(X) \
    X(131, "solver.steps", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, steps, "", 0, RANGE_ANY, DEP_NONE, 0, "CVODE internal steps since initialisation") \
    X(132, "solver.rhs_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, rhs_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Right-hand-side evaluations since initialisation") \
    X(133, "solver.jac_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, jac_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Jacobian evaluations since initialisation") \
    X(134, "solver.restarts", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, restarts, "", 0, RANGE_ANY, DEP_NONE, 0, "Solver (re)initialisations since initialisation, one per input discontinuity or state restore")

#define SOLVER_PARAMETER_ROWS(X) \
    X(301, "solver.max_steps", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_steps, "", 100000, RANGE_COUNT, DEP_NONE, 0, "Most CVODE steps within one fmi2DoStep") \
    X(302, "solver.max_order", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_order, "", 5, RANGE_BDF_ORDER, DEP_NONE, 0, "Highest BDF order (1 to 5)") \
    X(303, "solver.h_max", REAL, PARAMETER, FIXED, EXACT, SOLVER, h_max, "s", 0.0, RANGE_NONNEGATIVE, DEP_NONE, 0, "Largest internal step; 0 = no limit") \
    X(304, "solver.max_err_test_fails", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_err_test_fails, "", 7, RANGE_COUNT, DEP_NONE, 0, "Most error-test failures within one internal step")

#endif
