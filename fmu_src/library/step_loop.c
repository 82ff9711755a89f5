/* The harness's inner loop of a Co-Simulation run in C (deasim's
 * CoSimInstance.step_loop): for each step k, set the inputs to row k, step
 * from ts[k] by hs[k], read the outputs into row k, through the FMU's own
 * function pointers as the harness loaded them.  The same calls as the
 * Python loop with the same values, so the results are bit for bit the
 * same; without the interpreter between the calls. */
#include <stdbool.h>
#include <stddef.h>

#include "deafilm.h"

typedef int (*SetReal2)(void *c, const unsigned *vr, size_t n, const double *v);
typedef int (*DoStep2)(void *c, double t, double h, int no_set_prior);
typedef int (*SetFloat3)(void *c, const unsigned *vr, size_t n_vr, const double *v, size_t n_v);
typedef int (*DoStep3)(void *c, double t, double h, bool no_set_prior, bool *event, bool *terminate, bool *early,
                       double *last);

size_t deasim_step_loop(int fmi_version, void *set, void *step, void *get, void *component, const unsigned *in_vr,
                        size_t n_in, const unsigned *out_vr, size_t n_out, size_t n_steps, const double *ts,
                        const double *hs, const double *inputs, double *outputs, int *status, int *which)
{
    *status = 0;
    *which = -1;
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    for (size_t k = 0; k < n_steps; ++k) {
        const double *in = inputs + k * n_in;
        double *out = outputs + k * n_out;
        int s = fmi_version == 2 ? ((SetReal2)set)(component, in_vr, n_in, in)
                                 : ((SetFloat3)set)(component, in_vr, n_in, in, n_in);
        if (s > 1) return *status = s, *which = 0, k;
        s = fmi_version == 2 ? ((DoStep2)step)(component, ts[k], hs[k], 1)
                             : ((DoStep3)step)(component, ts[k], hs[k], true, &event, &terminate, &early, &last);
        if (s > 1) return *status = s, *which = 1, k;
        s = fmi_version == 2 ? ((SetReal2)get)(component, out_vr, n_out, out)
                             : ((SetFloat3)get)(component, out_vr, n_out, out, n_out);
        if (s > 1) return *status = s, *which = 2, k;
    }
    return n_steps;
}
