#include "var_table.h"

#include <math.h>
#include <stdio.h>

#include "solver.h"
#include "text.h"

int var_range_check(VarRange range, const char *name, double value, char *msg, size_t msg_len)
{
    const char *allowed = NULL;
    switch (range) {
    case RANGE_ANY:
        if (!isfinite(value)) allowed = "a finite number";
        break;
    case RANGE_POSITIVE:
        if (!(isfinite(value) && value > 0.0)) allowed = "(0, inf)";
        break;
    case RANGE_NONNEGATIVE:
        if (!(isfinite(value) && value >= 0.0)) allowed = "[0, inf)";
        break;
    case RANGE_AT_LEAST_ONE:
        if (!(isfinite(value) && value >= 1.0)) allowed = "[1, inf)";
        break;
    case RANGE_FRACTION:
        if (!(value >= 0.0 && value <= 1.0)) allowed = "[0, 1]";
        break;
    case RANGE_BOOLEAN:
        if (!(value == 0.0 || value == 1.0)) allowed = "false or true";
        break;
    case RANGE_COUNT:
        if (!(value >= 1.0 && value <= 2147483647.0)) allowed = "integers >= 1";
        break;
    case RANGE_BDF_ORDER:
        if (!(value >= 1.0 && value <= 5.0)) allowed = "integers 1 to 5";
        break;
    case RANGE_DEFORMATION:
        if (!(value >= 0.0 && value <= 2.0)) allowed = "0 (pure shear), 1 (uniaxial), 2 (equibiaxial)";
        break;
    case RANGE_MAX_STEPS:
        if (!(value >= 1.0 && value <= SOLVER_MAX_STEPS_LIMIT)) allowed = "integers 1 to 1000000";
        break;
    case RANGE_FAIL_COUNT:
        if (!(value >= 1.0 && value <= SOLVER_MAX_FAILS_LIMIT)) allowed = "integers 1 to 100";
        break;
    case RANGE_STEP_LIMIT:
        /* a shorter largest step would not advance the FMU's clock */
        if (!(value == 0.0 || (isfinite(value) && value >= SOLVER_H_MAX_FLOOR)))
            allowed = "0 (no limit) or [2^-40 = 9.094947e-13, inf) s";
        break;
    }
    if (allowed == NULL) return 0;
    snprintf(msg, msg_len, "%s = %s is out of range: allowed range is %s", name, TXT_NUM(value), allowed);
    return -1;
}
