/* The film as a material test specimen: the seed's QLV law (eqs. 13-23),
 * the same functions as the actuator's film (film_qlv.c), in the geometry of
 * a lab test (uniaxial, pure shear with or without a width prestretch,
 * equibiaxial) with the grip displacement imposed.
 *
 * The specimen has a gauge length L0 and an unstretched cross-section A0
 * normal to the load.  At a grip displacement d its stretch is
 * lambda = 1 + d / L0 and its force F = A0 sigma / lambda (eq. 23: the
 * current cross-section is A0 / lambda in all three deformations of an
 * incompressible film), so that the nominal stress is sigma / lambda.
 *
 * A membrane carries no compression: where sigma would be negative the
 * specimen is slack and its force is zero.  While it is slack, the
 * hereditary states go on following the imposed stretch (eq. 22 with
 * sigma_e of the grip stretch), as though the film were held flat: the
 * wrinkled film's in-plane stretch is, on average, still the grips'. */
#ifndef FILM_SPECIMEN_H
#define FILM_SPECIMEN_H

#include <stddef.h>

#include "film_qlv.h"

typedef struct {
    Deformation mode;
    double gauge_length; /* L0 (m) */
    double area;         /* A0 (m^2) */
    double lambda_p;     /* width prestretch of a pure-shear specimen (1: none) */
} SpecimenGeometry;

typedef struct {
    OgdenParams ogden;
    PronyParams prony;
} FilmLaw;

/* What a run gives at each sample. */
typedef struct {
    double *force;          /* N */
    double *nominal_stress; /* Pa, F / A0 */
    double *stretch;        /* lambda, 1 */
    unsigned char *slack;   /* 1 where the specimen carries no load */
} SpecimenOutputs;

/* Checks the geometry and the law (0, or -1 with a message naming the
 * value and its allowed range). */
int specimen_check(const SpecimenGeometry *g, const FilmLaw *law, char *msg, size_t msg_len);
/* Runs the specimen over n samples of time t (strictly increasing) and
 * grip displacement d (m), the displacement moving linearly in time between
 * samples; at t[0] the film has rested at d[0] for ever (relaxed).  Each
 * output array may be NULL.  stretch_step is the largest stretch substep
 * over which sigma_e is taken as linear in time (SPECIMEN_STRETCH_STEP by
 * default; the error of the hereditary integral falls as its square), in
 * [1e-6, 1].  Returns 0, or -1 with a message (a stretch that is not > 0, a
 * time that does not increase, a non-finite value). */
int specimen_run_with_step(const SpecimenGeometry *g, const FilmLaw *law, double stretch_step, size_t n,
                           const double *t, const double *d, const SpecimenOutputs *out, char *msg, size_t msg_len);
#define SPECIMEN_STRETCH_STEP 4e-3

#endif
