/* Minimal assertions for the C unit tests: each failure prints where and
 * what, and the test exits non-zero at the end. */
#ifndef CHECK_H
#define CHECK_H

#include <math.h>
#include <stdio.h>
#include <string.h>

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

/* Named cases: a test file lists its cases once,
 *     static const TestCase CASES[] = {CASE(name_of_one), ...};
 * and its main returns run_cases("suite", CASES, N, argc, argv), which runs
 * every case (or those named on the command line) and prints each with its
 * result, so that a failure says which behaviour broke. */
typedef struct {
    const char *name;
    void (*run)(void);
} TestCase;
#define CASE(fn) {#fn, fn}
#define N_CASES(cases) (sizeof(cases) / sizeof((cases)[0]))

static int run_cases(const char *suite, const TestCase *cases, size_t n, int argc, char **argv)
{
    int failed_cases = 0, ran = 0;
    for (size_t i = 0; i < n; ++i) {
        int wanted = argc < 2;
        for (int a = 1; a < argc; ++a) wanted |= strcmp(argv[a], cases[i].name) == 0;
        if (!wanted) continue;
        const int failures_before = check_failures, checks_before = check_count;
        cases[i].run();
        const int failed = check_failures - failures_before;
        printf("%s.%s: %s (%d checks)\n", suite, cases[i].name, failed ? "FAILED" : "ok",
               check_count - checks_before);
        failed_cases += failed != 0;
        ++ran;
    }
    printf("%s: %d cases, %d failed\n", suite, ran, failed_cases);
    return failed_cases || ran == 0 ? 1 : 0;
}

/* Central difference of f at x with step h. */
#define CENTRAL_DIFF(f, x, h) (((f)((x) + (h)) - (f)((x) - (h))) / (2.0 * (h)))

#endif
