/* The dynamic state of an instance (instance.c): what an FMU state saves
 * and the serialized blob holds, plain data, no pointers.  Its layout is
 * part of the interface token (gen_model_description.c). */
#ifndef INSTANCE_STATE_H
#define INSTANCE_STATE_H

#include "model_api.h"

#define STATE_MAGIC 0x44454153u /* "DEAS" */
#define BLOB_MAGIC 0x44454142u  /* "DEAB" */
#define BLOB_FORMAT 3u

typedef struct {
    ModelParams params;
    SolverParams solver;
    ModelInputs inputs;
    ModelOutputs outputs;
    SolverCounters counters;
    double y[MODEL_NSTATES]; /* Co-Simulation: the solver's state; Model Exchange: the environment's */
    ModelReference ref;      /* what the state in y refers to */
    /* Model Exchange: what the environment's states in y are measured from
     * (model_me_offsets, taken at the last event): the physical state is
     * y + me_offset; 0 in Co-Simulation */
    double me_offset[MODEL_NSTATES];
    double time, start_time, stop_time, rtol;
    int stop_time_defined;
    int mode, kind;
    /* Co-Simulation: outputs are evaluated at traj.t0 + tau_out on the last
     * step's trajectory after a step, and at the inputs (tau_out = 0) once x,
     * v or a has been set.  Model Exchange: traj is the inputs since they
     * were set, evaluated at the current time. */
    double tau_out;
    ModelTrajectory traj; /* on the FMU's clock in Co-Simulation */
    double last_h;        /* clock length of the last step */
    int outputs_dirty;
    int stale_warned; /* "outputs not updated" said once until the inputs change */
    int restart_pending;
    /* Model Exchange: the latest time the environment evaluated the model at
     * in continuous time since the last event, and whether inputs set since
     * then jumped although its solver had already evaluated past them */
    double t_evaluated;
    int input_jump;
    int inputs_pending;           /* inputs set since the model was last evaluated */
    ModelTrajectory pending_from; /* the trajectory before the first of them */
    /* Model Exchange: the diagonal of the states' Jacobian where the
     * environment's solver last restarted (stiffness_ref_set), against which
     * a completed step judges how far the stiffness has moved since */
    double stiffness_ref[MODEL_NSTATES];
    int stiffness_ref_set;
    int terminated;
    unsigned warn_flags; /* the model's warnings, for one per crossing */
    double last_successful_time;
} DynState;

#endif
