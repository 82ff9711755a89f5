#include "text.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

const char *text_num(char *buf, double v)
{
    for (int digits = 6; digits <= 17; ++digits) {
        snprintf(buf, 32, "%.*g", digits, v);
        if (!isfinite(v) || strtod(buf, NULL) == v) break;
    }
    return buf;
}

const char *text_bound(char *buf, double v)
{
    snprintf(buf, 32, "%.6g", v);
    return buf;
}
