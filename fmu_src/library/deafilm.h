/* The film's physics as a shared library (libdeafilm), for the Python
 * harness's identification of film constants from lab tests (deasim
 * identify): the specimen of film_specimen.h and the elastic law of
 * film_qlv.h, the same C as the FMUs', behind a flat C interface that
 * ctypes can call.  Nothing here keeps state between calls. */
#ifndef DEAFILM_H
#define DEAFILM_H

#include <stddef.h>

#if defined(_WIN32)
#define DEAFILM_API __declspec(dllexport)
#else
#define DEAFILM_API __attribute__((visibility("default")))
/* deasim's step loop (step_loop.c): n_steps Co-Simulation steps of an FMI
 * 2 (fmi_version 2: fmi2SetReal, fmi2DoStep, fmi2GetReal) or FMI 3 instance
 * (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64), inputs and outputs row-major
 * (n_in and n_out per row).  Returns the steps done; at a call that returns
 * more than a warning, its status and which call (0 set, 1 step, 2 get). */
DEAFILM_API size_t deasim_step_loop(int fmi_version, void *set, void *step, void *get, void *component,
                                    const unsigned *in_vr, size_t n_in, const unsigned *out_vr, size_t n_out,
                                    size_t n_steps, const double *ts, const double *hs, const double *inputs,
                                    double *outputs, int *status, int *which);

#endif

/* Raised when a signature changes; the harness refuses another version. */
#define DEAFILM_ABI_VERSION 3

DEAFILM_API int deafilm_abi_version(void);
/* The largest term counts the law takes. */
DEAFILM_API int deafilm_max_ogden_terms(void);
DEAFILM_API int deafilm_max_prony_terms(void);

/* A specimen run (film_specimen.h): mode 0 pure shear, 1 uniaxial, 2
 * equibiaxial; SI units; stretch_step the largest substep of the stretch
 * (0: SPECIMEN_STRETCH_STEP); force, nominal_stress and slack may be NULL.
 * Returns 0, or -1 with the reason in msg. */
DEAFILM_API int deafilm_specimen_run(int mode, double gauge_length, double area, double lambda_p, double stretch_step,
                                     int n_ogden,
                                     const double *mu, const double *alpha, int n_prony, const double *c,
                                     const double *nu, size_t n, const double *t, const double *d, double *force,
                                     double *nominal_stress, unsigned char *slack, char *msg, size_t msg_len);

/* The elastic Cauchy stress (eq. 13) and its derivative d sigma / d lambda
 * (eq. 17) at n stretches in a deformation (lambda_p: pure shear only).
 * Returns 0, or -1 with msg. */
DEAFILM_API int deafilm_elastic(int mode, double lambda_p, int n_ogden, const double *mu, const double *alpha,
                                size_t n, const double *lambda, double *sigma, double *stiffness, char *msg,
                                size_t msg_len);

/* deasim's step loop (step_loop.c): n_steps Co-Simulation steps of an FMI
 * 2 (fmi_version 2: fmi2SetReal, fmi2DoStep, fmi2GetReal) or FMI 3 instance
 * (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64), inputs and outputs row-major
 * (n_in and n_out per row).  Returns the steps done; at a call that returns
 * more than a warning, its status and which call (0 set, 1 step, 2 get). */
DEAFILM_API size_t deasim_step_loop(int fmi_version, void *set, void *step, void *get, void *component,
                                    const unsigned *in_vr, size_t n_in, const unsigned *out_vr, size_t n_out,
                                    size_t n_steps, const double *ts, const double *hs, const double *inputs,
                                    double *outputs, int *status, int *which);

#endif
