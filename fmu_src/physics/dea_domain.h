/* Where the actuator's model holds: the checks of dea_model_build on what
 * only holds together (the film's law and deformation, the Maxwell stress
 * at breakdown, the frame's reach, the resistances), and the domain of the
 * positions and voltages the model accepts, each refusal with a message
 * naming the value and its allowed range. */
#ifndef DEA_DOMAIN_H
#define DEA_DOMAIN_H

#include "dea_model.h"

/* The film's law and deformation hold together: sum c_i <= 1 (eq. 14), a
 * stable elastic response (eq. 13), a prestretch and a frame only for the
 * seed's pure shear.  0, or -1 with the message. */
int dea_law_check(const DeaParams *p, char *msg, size_t msg_len);
/* The domain of a model whose subsystems are assembled: its film's finite
 * range, the frame's usable reach and the voltage limit's coefficients in
 * m, after the checks that need them.  0, or -1 with the message. */
int dea_domain_build(const DeaParams *p, DeaModel *m, char *msg, size_t msg_len);
/* The film's finite range: positions at which its thickness (eq. 1),
 * capacitance (eq. 2) and every power of its elastic stress (eq. 13) stay
 * within [1/DEA_MAGNITUDE_LIMIT, DEA_MAGNITUDE_LIMIT]; closed forms in the
 * logarithms of the parameters.  Empty (min > max) if there is none. */
void dea_film_range(const DeaModel *m, double *x_min, double *x_max);
/* Checks that the film stays finite over [x_lo, x_hi] ("what" says where the
 * range comes from); the message names the Ogden exponent and its allowed
 * range when a power of eq. (13) is what overflows. */
int dea_film_range_check(const DeaModel *m, double x_lo, double x_hi, const char *what, char *msg,
                         size_t msg_len);
/* Checks that a position is inside the model's domain (x > 0, in the
 * frame's usable reach, in the film's finite range); returns 0, or -1 with a
 * message naming the allowed range, or the parameter that narrows it. */
int dea_position_check(const DeaModel *m, double x, const char *what, char *msg, size_t msg_len);
/* The largest |V_B| for which the Maxwell force (eq. 7), the source power
 * V_B^2 / R_E, the leakage V_B^2 / R_L and the electrostatic energy
 * C V_B^2 / 2 stay within
 * DEA_MAGNITUDE_LIMIT at positions up to x_max. */
double dea_voltage_limit(const DeaModel *m, double x_max);
/* |V_B| within that limit: 0, or -1 with a message giving the allowed range
 * "... V <where> <x_max> m" (where: "at x up to", for instance). */
int dea_voltage_check(const DeaModel *m, double V_B, double x_max, const char *where, char *msg, size_t msg_len);


#endif
