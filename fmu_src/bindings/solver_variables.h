/* The rows of the instance's own variables, the same in every FMU on the
 * instance core (var_table.h): the solver's counters and settings. */
#ifndef SOLVER_VARIABLES_H
#define SOLVER_VARIABLES_H

/* Counters (131-134) and settings (301-305). */
#define SOLVER_COUNTER_ROWS(X) \
    X(131, "solver.steps", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, steps, "", 0, RANGE_ANY, DEP_NONE, 0, "CVODE internal steps since initialisation") \
    X(132, "solver.rhs_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, rhs_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Right-hand-side evaluations since initialisation") \
    X(133, "solver.jac_evals", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, jac_evals, "", 0, RANGE_ANY, DEP_NONE, 0, "Jacobian evaluations since initialisation") \
    X(134, "solver.restarts", INTEGER, OUTPUT, DISCRETE, CALCULATED, COUNTER, restarts, "", 0, RANGE_ANY, DEP_NONE, 0, "Solver (re)initialisations since initialisation, one per input discontinuity or state restore")

/* Every setting the CVODE driver takes (SolverLimits, solver.h) has its row
 * here, and SolverParams is that struct: a field without a row does not
 * compile (model_api.h checks the sizes).  The defaults are SUNDIALS' own
 * (CVODE's max order 5, 7 error-test and 10 convergence failures per step,
 * no largest step) except max_steps, which counts internal steps per
 * doStep (CVODE's mxstep counts per CVode call, one step each here).  The
 * ranges bound the work of every doStep (docs/performance.md, "Bounded work"). */
#define SOLVER_PARAMETER_ROWS(X) \
    X(301, "solver.max_steps", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_steps, "", 100000, RANGE_MAX_STEPS, DEP_NONE, 0, "Most CVODE internal steps within one doStep (1 to 1000000)") \
    X(302, "solver.max_order", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_order, "", 5, RANGE_BDF_ORDER, DEP_NONE, 0, "Highest BDF order (1 to 5)") \
    X(303, "solver.h_max", REAL, PARAMETER, FIXED, EXACT, SOLVER, h_max, "s", 0.0, RANGE_STEP_LIMIT, DEP_NONE, 0, "Largest internal step: 0 = no limit, else at least 2^-40 s and the FMU clock's resolution 2^-40 max(1, |t|)") \
    X(304, "solver.max_err_test_fails", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_err_test_fails, "", 7, RANGE_FAIL_COUNT, DEP_NONE, 0, "Most error-test failures within one internal step (1 to 100)") \
    X(305, "solver.max_conv_fails", INTEGER, PARAMETER, FIXED, EXACT, SOLVER, max_conv_fails, "", 10, RANGE_FAIL_COUNT, DEP_NONE, 0, "Most nonlinear convergence failures within one internal step (1 to 100)")

#endif
