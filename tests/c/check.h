/* Minimal assertions for the C unit tests: each failure prints where and
 * what, and the test exits non-zero at the end. */
#ifndef CHECK_H
#define CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond)                                                               \
    do {                                                                          \
        ++check_count;                                                            \
        if (!(cond)) {                                                            \
            ++check_failures;                                                     \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                         \
    } while (0)

/* |a - b| <= rtol * max(|a|, |b|) + atol */
#define CHECK_CLOSE(a, b, rtol, atol)                                                        \
    do {                                                                                     \
        ++check_count;                                                                       \
        const double ca_ = (a), cb_ = (b);                                                   \
        if (!(fabs(ca_ - cb_) <= (rtol) * fmax(fabs(ca_), fabs(cb_)) + (atol))) {            \
            ++check_failures;                                                                \
            fprintf(stderr, "%s:%d: %s = %.17g differs from %s = %.17g\n", __FILE__, __LINE__, \
                    #a, ca_, #b, cb_);                                                       \
        }                                                                                    \
    } while (0)

static int check_report(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

/* Central difference of f at x with step h. */
#define CENTRAL_DIFF(f, x, h) (((f)((x) + (h)) - (f)((x) - (h))) / (2.0 * (h)))

#endif
