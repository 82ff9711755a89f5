#include "film_specimen.h"

#include <math.h>
#include <stdio.h>

#include "text.h"

/* The largest change of stretch over which sigma_e is taken as linear in
 * time (qlv_history_advance, SPECIMEN_STRETCH_STEP): an interval that moves
 * the stretch further is cut into substeps.  The error of the hereditary integral is of the order
 * of the curvature of sigma_e(lambda) times the substep squared: 4e-3 in
 * stretch keeps it near 1e-7 of the peak force on the seed's ramp-hold
 * (against the FMU's CVODE at 1e-11: 5e-8 of the peak), far below what lab
 * data resolve, at a quarter of the cost of 1e-3. */
/* A substep count that bounds the work of a sample whatever its stretch. */
#define SPECIMEN_MAX_SUBSTEPS 100000

static const char *const MODE_NAME[DEFORMATION_COUNT] = {"pure-shear", "uniaxial", "equibiaxial"};

static int check_positive(const char *name, double v, const char *unit, char *msg, size_t msg_len)
{
    if (isfinite(v) && v > 0.0) return 0;
    snprintf(msg, msg_len, "%s = %s %s is out of range: allowed range is (0, inf)", name, TXT_NUM(v), unit);
    return -1;
}

static int check_law(const FilmLaw *law, char *msg, size_t msg_len)
{
    const OgdenParams *o = &law->ogden;
    const PronyParams *p = &law->prony;
    if (o->n < 1 || o->n > OGDEN_MAX_TERMS) {
        snprintf(msg, msg_len, "Ogden terms = %d is out of range: allowed range is [1, %d]", o->n, OGDEN_MAX_TERMS);
        return -1;
    }
    if (p->n < 0 || p->n > PRONY_MAX_TERMS) {
        snprintf(msg, msg_len, "Prony terms = %d is out of range: allowed range is [0, %d]", p->n, PRONY_MAX_TERMS);
        return -1;
    }
    for (int i = 0; i < p->n; ++i) {
        if (!(p->c[i] >= 0.0 && p->c[i] <= 1.0)) {
            snprintf(msg, msg_len, "prony.c%d = %s is out of range: allowed range is [0, 1]", i + 1, TXT_NUM(p->c[i]));
            return -1;
        }
        char name[24];
        snprintf(name, sizeof name, "prony.nu%d", i + 1);
        if (check_positive(name, p->nu[i], "1/s", msg, msg_len) != 0) return -1;
    }
    return qlv_law_check(o, p, msg, msg_len);
}

int specimen_check(const SpecimenGeometry *g, const FilmLaw *law, char *msg, size_t msg_len)
{
    if (!((int)g->mode >= 0 && (int)g->mode < DEFORMATION_COUNT)) {
        snprintf(msg, msg_len, "specimen mode = %d is out of range: allowed values are 0 (pure shear), "
                 "1 (uniaxial), 2 (equibiaxial)", (int)g->mode);
        return -1;
    }
    if (check_positive("gauge length", g->gauge_length, "m", msg, msg_len) != 0) return -1;
    if (check_positive("cross-section", g->area, "m^2", msg, msg_len) != 0) return -1;
    if (!(isfinite(g->lambda_p) && g->lambda_p >= 1.0)) {
        snprintf(msg, msg_len, "prestretch = %s is out of range: allowed range is [1, inf)", TXT_NUM(g->lambda_p));
        return -1;
    }
    if (g->mode != DEFORMATION_PURE_SHEAR && g->lambda_p != 1.0) {
        snprintf(msg, msg_len, "prestretch = %s is out of range for a %s specimen: a width prestretch belongs to "
                 "pure shear; allowed value is 1", TXT_NUM(g->lambda_p), MODE_NAME[g->mode]);
        return -1;
    }
    return check_law(law, msg, msg_len);
}

/* The stretch at grip displacement d, checked. */
static int stretch_of(const SpecimenGeometry *g, size_t k, double t, double d, double *lambda, char *msg,
                      size_t msg_len)
{
    *lambda = 1.0 + d / g->gauge_length;
    if (isfinite(t) && isfinite(d) && *lambda > 0.0) return 0;
    snprintf(msg, msg_len,
             "sample %zu (t = %s s): displacement = %s m is out of range: allowed range is (-%s, inf) m "
             "(a stretch 1 + d / L0 > 0), finite time", k, TXT_NUM(t), TXT_NUM(d), TXT_NUM(g->gauge_length));
    return -1;
}

static void store(const SpecimenOutputs *out, size_t k, double lambda, double sigma, double area)
{
    const int slack = !(sigma > 0.0);
    const double stress = slack ? 0.0 : sigma / lambda; /* nominal: F / A0 */
    if (out->force) out->force[k] = stress * area;
    if (out->nominal_stress) out->nominal_stress[k] = stress;
    if (out->stretch) out->stretch[k] = lambda;
    if (out->slack) out->slack[k] = (unsigned char)slack;
}

int specimen_run_with_step(const SpecimenGeometry *g, const FilmLaw *law, double stretch_step, size_t n,
                           const double *t, const double *d, const SpecimenOutputs *out, char *msg, size_t msg_len)
{
    if (specimen_check(g, law, msg, msg_len) != 0) return -1;
    if (!(stretch_step >= 1e-6 && stretch_step <= 1.0)) {
        snprintf(msg, msg_len, "stretch step = %s is out of range: allowed range is [1e-6, 1]", TXT_NUM(stretch_step));
        return -1;
    }
    if (n == 0) return 0;
    const OgdenPrestretched elastic = ogden_in(&law->ogden, g->mode, g->lambda_p);
    double lambda;
    if (stretch_of(g, 0, t[0], d[0], &lambda, msg, msg_len) != 0) return -1;
    double sigma_e = ogden_stress_at(&elastic, lambda);
    double h[PRONY_MAX_TERMS] = {0.0};
    qlv_relaxed_history(&law->prony, sigma_e, h); /* rested at d[0] for ever */
    store(out, 0, lambda, qlv_stress(&law->prony, sigma_e, h), g->area);
    for (size_t k = 1; k < n; ++k) {
        double lambda_to;
        if (stretch_of(g, k, t[k], d[k], &lambda_to, msg, msg_len) != 0) return -1;
        const double dt = t[k] - t[k - 1];
        if (!(dt > 0.0)) {
            snprintf(msg, msg_len, "sample %zu: time = %s s is out of range: allowed range is (%s, inf) s "
                     "(time must increase)", k, TXT_NUM(t[k]), TXT_NUM(t[k - 1]));
            return -1;
        }
        const double moves = fabs(lambda_to - lambda) / stretch_step;
        const int substeps = moves < 1.0 ? 1 : moves < SPECIMEN_MAX_SUBSTEPS ? (int)ceil(moves) : SPECIMEN_MAX_SUBSTEPS;
        const double lambda_from = lambda, dt_sub = dt / substeps;
        double decay[PRONY_MAX_TERMS];
        for (int i = 0; i < law->prony.n; ++i) decay[i] = exp(-law->prony.nu[i] * dt_sub);
        for (int s = 1; s <= substeps; ++s) {
            const double l = s == substeps ? lambda_to : lambda_from + (lambda_to - lambda_from) * s / substeps;
            const double sigma_next = ogden_stress_at(&elastic, l);
            qlv_history_advance_with(&law->prony, decay, sigma_e, sigma_next, dt_sub, h);
            sigma_e = sigma_next;
        }
        lambda = lambda_to;
        const double sigma = qlv_stress(&law->prony, sigma_e, h);
        if (!isfinite(sigma)) {
            snprintf(msg, msg_len, "sample %zu (t = %s s): the stress at stretch %s is not finite: the Ogden "
                     "powers of eq. 13 overflow there", k, TXT_NUM(t[k]), TXT_NUM(lambda));
            return -1;
        }
        store(out, k, lambda, sigma, g->area);
    }
    return 0;
}
