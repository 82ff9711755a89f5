/* The FMI 2.0 shim (Co-Simulation and Model Exchange) over the instance
 * core: each function checks that its standard allows it in the instance's
 * mode and interface, translates its signature and maps the status.  An
 * illegal call returns fmi2Error with a message and leaves the instance as
 * it was. */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#include "core_api.h"

/* ---- which calls each interface allows in which mode ----------------------------
 * FMI 2.0.4, 3.2.3 (Model Exchange) and 4.2.4 (Co-Simulation), the tables of
 * allowed calls, column by column: instantiated, Initialization Mode, Event
 * Mode, Continuous-Time Mode, stepComplete, stepFailed, terminated (this FMU
 * never is in stepInProgress or stepCanceled: fmi2DoStep never returns
 * fmi2Pending).  A cell with a condition (1-8) is allowed here and the
 * condition on the variable is the core's (settable, readable).  The tests
 * hold these masks against the same tables written from the standard's text
 * (tests/python/test_call_table.py). */

#define CS INST_CS
#define ME INST_ME
#define BOTH INST_BOTH
#define ALL_MODES MODE_ANY

typedef InstAllowed Allowed;

static const Allowed A_SETUP = {BOTH, MODE_INSTANTIATED};
static const Allowed A_ENTER_INIT = {BOTH, MODE_INSTANTIATED};
static const Allowed A_EXIT_INIT = {BOTH, MODE_INIT};
/* ME: Event and Continuous-Time Mode; CS: stepComplete and stepFailed */
static const Allowed A_TERMINATE = {BOTH, MODE_RUNNING};
static const Allowed A_ANY = {BOTH, ALL_MODES};
/* fmi2GetXXX: condition 2 in Initialization Mode, never in instantiated */
static const Allowed A_GET = {BOTH, MODE_INIT | MODE_RUNNING | MODE_TERMINATED};
/* fmi2SetReal: 1, 3, 4 and 5 (ME); 1, 3 and 6 (CS, stepComplete only) */
static const Allowed A_SET_REAL = {BOTH, MODE_INSTANTIATED | MODE_INIT | MODE_EVENT | MODE_CONTINUOUS | MODE_STEP_COMPLETE};
/* fmi2SetInteger, Boolean, String: not in Continuous-Time Mode */
static const Allowed A_SET_DISCRETE = {BOTH, MODE_INSTANTIATED | MODE_INIT | MODE_EVENT | MODE_STEP_COMPLETE};
static const Allowed A_DIRECTIONAL = {BOTH, MODE_INIT | MODE_RUNNING | MODE_TERMINATED};
/* Co-Simulation */
static const Allowed A_DO_STEP = {CS, MODE_STEP_COMPLETE}; /* after fmi2Discard: fmi2SetFMUstate, then fmi2DoStep */
static const Allowed A_CANCEL_STEP = {CS, 0};               /* stepInProgress only, never reached here */
static const Allowed A_STATUS = {CS, MODE_CS_RUNNING | MODE_TERMINATED};
static const Allowed A_INPUT_DERIVATIVES = {CS, MODE_INSTANTIATED | MODE_INIT | MODE_STEP_COMPLETE};
static const Allowed A_OUTPUT_DERIVATIVES = {CS, MODE_CS_RUNNING | MODE_TERMINATED};
/* Model Exchange */
static const Allowed A_SET_TIME = {ME, MODE_CONTINUOUS}; /* Event Mode (8) only for a pure discrete-time FMU */
static const Allowed A_SET_STATES = {ME, MODE_CONTINUOUS};
static const Allowed A_GET_STATES = {ME, MODE_INIT | MODE_ME_RUNNING | MODE_TERMINATED};
static const Allowed A_NOMINALS = {ME, MODE_INSTANTIATED | MODE_INIT | MODE_ME_RUNNING | MODE_TERMINATED};
static const Allowed A_EVENT_MODE = {ME, MODE_EVENT | MODE_CONTINUOUS};
static const Allowed A_NEW_DISCRETE = {ME, MODE_EVENT};
static const Allowed A_CONTINUOUS = {ME, MODE_EVENT};
static const Allowed A_COMPLETED_STEP = {ME, MODE_CONTINUOUS};

/* FMI 2's names of the modes are the core's */
static const char *mode_text(InstMode m) { return inst_mode_name(m); }

/* Every function starts here: a NULL instance, a function of the other
 * interface or a call in the wrong mode is refused with a message. */
static int allowed(Instance *c, const char *fn, Allowed a) { return inst_allowed(c, fn, a, "mode", mode_text); }

#define CHECK(fn, a)                                        \
    Instance *c = (Instance *)component;                    \
    if (!allowed(c, fn, a)) return fmi2Error

#define CHECK_ARRAY(fn, ptr, n)                                                                           \
    do {                                                                                                  \
        if ((n) > 0 && (ptr) == NULL) {                                                                   \
            inst_log_error(c, "%s: %s is NULL but %zu values were asked for", fn, #ptr, (size_t)(n));      \
            return fmi2Error;                                                                             \
        }                                                                                                 \
    } while (0)

/* FMI 2 declares no variable at value reference 0 (FMI 3's time is there):
 * a call that names it is refused like any undeclared reference. */
static int declared(Instance *c, const char *fn, const fmi2ValueReference vr[], size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (vr[i] == INST_TIME_VR) {
            inst_log_error(c, "%s: value reference %u is not declared in this FMU (FMI 2 has no time variable; "
                              "the model description lists the value references)", fn, vr[i]);
            return 0;
        }
    return 1;
}

static fmi2Status status(InstStatus s)
{
    switch (s) {
    case INST_OK: return fmi2OK;
    case INST_WARNING: return fmi2Warning;
    case INST_DISCARD: return fmi2Discard;
    default: return fmi2Error;
    }
}

/* The FMI 2 logger treats its message as a format and some loggers (ctypes
 * ones) pass no arguments along: the text is the format itself, with any '%'
 * taken out. */
typedef struct {
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
} Fmi2Env;

static void log_fmi2(void *env, const char *name, InstStatus s, const char *category, const char *message)
{
    const Fmi2Env *e = env;
    char text[1600];
    snprintf(text, sizeof text, "%s", message);
    for (char *p = text; *p; ++p)
        if (*p == '%') *p = ' ';
    e->logger(e->env, name, status(s), category, text);
}

/* ---- inquiry and life cycle --------------------------------------------------- */

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[])
{
    CHECK("fmi2SetDebugLogging", A_ANY);
    CHECK_ARRAY("fmi2SetDebugLogging", categories, nCategories);
    return status(inst_set_debug_logging(c, "fmi2SetDebugLogging", loggingOn, nCategories, categories));
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation, (void)visible;
    const Fmi2Env env = {functions ? functions->logger : NULL, functions ? functions->componentEnvironment : NULL};
    const char *name = instanceName ? instanceName : "";
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
        if (env.logger) {
            char text[256];
            snprintf(text, sizeof text,
                     "fmi2Instantiate: fmuType %d refused: allowed are Model Exchange (fmi2ModelExchange = 0) and "
                     "Co-Simulation (fmi2CoSimulation = 1)",
                     (int)fmuType);
            env.logger(env.env, name, fmi2Error, "logStatusError", text);
        }
        return NULL;
    }
    return inst_new(fmuType == fmi2CoSimulation ? KIND_CO_SIMULATION : KIND_MODEL_EXCHANGE, name, fmuGUID,
                    env.logger ? log_fmi2 : NULL, &env, sizeof env, loggingOn, 0, "fmi2Instantiate");
}

FMI2_Export void fmi2FreeInstance(fmi2Component component) { inst_free((Instance *)component); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    CHECK("fmi2SetupExperiment", A_SETUP);
    return status(inst_setup(c, "fmi2SetupExperiment", toleranceDefined, tolerance, startTime, stopTimeDefined,
                             stopTime));
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component component)
{
    CHECK("fmi2EnterInitializationMode", A_ENTER_INIT);
    return status(inst_enter_init(c));
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component component)
{
    CHECK("fmi2ExitInitializationMode", A_EXIT_INIT);
    return status(inst_exit_init(c, "fmi2ExitInitializationMode"));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component component)
{
    CHECK("fmi2Terminate", A_TERMINATE);
    return status(inst_terminate(c));
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component component)
{
    CHECK("fmi2Reset", A_ANY);
    return status(inst_reset(c));
}

/* ---- getters and setters ---------------------------------------------------------- */

#define GETSET(fn, kind, ctype, core, mask)                                                                     \
    FMI2_Export fmi2Status fn(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, kind value[]) \
    {                                                                                                            \
        CHECK(#fn, mask);                                                                                        \
        CHECK_ARRAY(#fn, vr, nvr);                                                                               \
        CHECK_ARRAY(#fn, value, nvr);                                                                            \
        if (!declared(c, #fn, vr, nvr)) return fmi2Error;                                                        \
        return status(core(c, #fn, vr, nvr, (ctype *)value));                                                     \
    }

GETSET(fmi2GetReal, fmi2Real, double, inst_get_real, A_GET)
GETSET(fmi2GetInteger, fmi2Integer, int, inst_get_int, A_GET)
GETSET(fmi2GetBoolean, fmi2Boolean, int, inst_get_bool, A_GET)
GETSET(fmi2SetReal, const fmi2Real, const double, inst_set_real, A_SET_REAL)
GETSET(fmi2SetInteger, const fmi2Integer, const int, inst_set_int, A_SET_DISCRETE)
GETSET(fmi2SetBoolean, const fmi2Boolean, const int, inst_set_bool, A_SET_DISCRETE)

FMI2_Export fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[])
{
    CHECK("fmi2GetString", A_GET);
    CHECK_ARRAY("fmi2GetString", vr, nvr);
    CHECK_ARRAY("fmi2GetString", value, nvr);
    return status(inst_no_such_variables(c, "fmi2GetString", "String", vr, nvr));
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    CHECK("fmi2SetString", A_SET_DISCRETE);
    CHECK_ARRAY("fmi2SetString", vr, nvr);
    CHECK_ARRAY("fmi2SetString", value, nvr);
    return status(inst_no_such_variables(c, "fmi2SetString", "String", vr, nvr));
}

/* ---- FMU state -------------------------------------------------------------------- */

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    CHECK("fmi2GetFMUstate", A_ANY);
    return status(inst_get_state(c, "fmi2GetFMUstate", FMUstate));
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate)
{
    CHECK("fmi2SetFMUstate", A_ANY);
    return status(inst_set_state(c, "fmi2SetFMUstate", FMUstate));
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    CHECK("fmi2FreeFMUstate", A_ANY);
    return status(inst_free_state(c, "fmi2FreeFMUstate", FMUstate));
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size)
{
    CHECK("fmi2SerializedFMUstateSize", A_ANY);
    return status(inst_serialized_size(c, "fmi2SerializedFMUstateSize", FMUstate, size));
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size)
{
    CHECK("fmi2SerializeFMUstate", A_ANY);
    return status(inst_serialize(c, "fmi2SerializeFMUstate", FMUstate, (unsigned char *)serializedState, size));
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate)
{
    CHECK("fmi2DeSerializeFMUstate", A_ANY);
    return status(inst_deserialize(c, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState, size,
                                   FMUstate));
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    CHECK("fmi2GetDirectionalDerivative", A_DIRECTIONAL);
    CHECK_ARRAY("fmi2GetDirectionalDerivative", vUnknown_ref, nUnknown);
    CHECK_ARRAY("fmi2GetDirectionalDerivative", dvUnknown, nUnknown);
    CHECK_ARRAY("fmi2GetDirectionalDerivative", vKnown_ref, nKnown);
    CHECK_ARRAY("fmi2GetDirectionalDerivative", dvKnown, nKnown);
    if (!declared(c, "fmi2GetDirectionalDerivative", vUnknown_ref, nUnknown) ||
        !declared(c, "fmi2GetDirectionalDerivative", vKnown_ref, nKnown))
        return fmi2Error;
    return status(inst_directional_derivative(c, "fmi2GetDirectionalDerivative", vUnknown_ref, nUnknown, vKnown_ref,
                                              nKnown, dvKnown, dvUnknown));
}

/* ---- Co-Simulation ---------------------------------------------------------------- */

FMI2_Export fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK("fmi2DoStep", A_DO_STEP);
    InstStepResult r;
    return status(inst_do_step(c, "fmi2DoStep", currentCommunicationPoint, communicationStepSize, &r));
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component component)
{
    CHECK("fmi2CancelStep", A_CANCEL_STEP);
    inst_log_error(c, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here, there is nothing to cancel");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    CHECK("fmi2SetRealInputDerivatives", A_INPUT_DERIVATIVES);
    inst_log_error(c, "fmi2SetRealInputDerivatives: canInterpolateInputs is false; set the inputs v and a instead");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[],
                                                    size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    CHECK("fmi2GetRealOutputDerivatives", A_OUTPUT_DERIVATIVES);
    inst_log_error(c, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s, fmi2Status *value)
{
    (void)value;
    CHECK("fmi2GetStatus", A_STATUS);
    inst_log_error(c, "fmi2GetStatus: status kind %d is not provided (fmi2DoStep never returns fmi2Pending)", (int)s);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value)
{
    CHECK("fmi2GetRealStatus", A_STATUS);
    if (s != fmi2LastSuccessfulTime || !value) {
        inst_log_error(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided, with a non-NULL value");
        return fmi2Error;
    }
    *value = inst_last_successful_time(c);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)value;
    CHECK("fmi2GetIntegerStatus", A_STATUS);
    inst_log_error(c, "fmi2GetIntegerStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean *value)
{
    CHECK("fmi2GetBooleanStatus", A_STATUS);
    if (s != fmi2Terminated || !value) {
        inst_log_error(c, "fmi2GetBooleanStatus: only fmi2Terminated is provided, with a non-NULL value");
        return fmi2Error;
    }
    *value = inst_terminated(c) ? fmi2True : fmi2False;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s, fmi2String *value)
{
    (void)value;
    CHECK("fmi2GetStringStatus", A_STATUS);
    inst_log_error(c, "fmi2GetStringStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

/* ---- Model Exchange --------------------------------------------------------------- */

FMI2_Export fmi2Status fmi2EnterEventMode(fmi2Component component)
{
    CHECK("fmi2EnterEventMode", A_EVENT_MODE);
    return status(inst_enter_event_mode(c));
}

FMI2_Export fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info)
{
    CHECK("fmi2NewDiscreteStates", A_NEW_DISCRETE);
    CHECK_ARRAY("fmi2NewDiscreteStates", info, 1);
    int changed, nominals_changed, terminate, next_defined;
    double next;
    const InstStatus s = inst_update_discrete(c, &changed, &nominals_changed, &terminate, &next_defined, &next);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = terminate ? fmi2True : fmi2False;
    info->nominalsOfContinuousStatesChanged = nominals_changed ? fmi2True : fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = next_defined ? fmi2True : fmi2False;
    info->nextEventTime = next;
    return status(s);
}

FMI2_Export fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component)
{
    CHECK("fmi2EnterContinuousTimeMode", A_CONTINUOUS);
    return status(inst_enter_continuous(c));
}

FMI2_Export fmi2Status fmi2CompletedIntegratorStep(fmi2Component component,
                                                   fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK("fmi2CompletedIntegratorStep", A_COMPLETED_STEP);
    CHECK_ARRAY("fmi2CompletedIntegratorStep", enterEventMode, 1);
    CHECK_ARRAY("fmi2CompletedIntegratorStep", terminateSimulation, 1);
    int event, terminate;
    const InstStatus s = inst_completed_integrator_step(c, &event, &terminate);
    *enterEventMode = event ? fmi2True : fmi2False;
    *terminateSimulation = terminate ? fmi2True : fmi2False;
    return status(s);
}

FMI2_Export fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time)
{
    CHECK("fmi2SetTime", A_SET_TIME);
    return status(inst_set_time(c, time));
}

FMI2_Export fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx)
{
    CHECK("fmi2SetContinuousStates", A_SET_STATES);
    CHECK_ARRAY("fmi2SetContinuousStates", x, nx);
    return status(inst_set_states(c, "fmi2SetContinuousStates", x, nx));
}

FMI2_Export fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx)
{
    CHECK("fmi2GetDerivatives", A_GET_STATES);
    CHECK_ARRAY("fmi2GetDerivatives", derivatives, nx);
    return status(inst_get_derivatives(c, "fmi2GetDerivatives", derivatives, nx));
}

FMI2_Export fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[], size_t ni)
{
    CHECK("fmi2GetEventIndicators", A_GET_STATES);
    CHECK_ARRAY("fmi2GetEventIndicators", eventIndicators, ni);
    return status(inst_get_event_indicators(c, "fmi2GetEventIndicators", eventIndicators, ni));
}

FMI2_Export fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx)
{
    CHECK("fmi2GetContinuousStates", A_GET_STATES);
    CHECK_ARRAY("fmi2GetContinuousStates", x, nx);
    return status(inst_get_states(c, "fmi2GetContinuousStates", x, nx));
}

FMI2_Export fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[], size_t nx)
{
    CHECK("fmi2GetNominalsOfContinuousStates", A_NOMINALS);
    CHECK_ARRAY("fmi2GetNominalsOfContinuousStates", x_nominal, nx);
    return status(inst_get_nominals(c, "fmi2GetNominalsOfContinuousStates", x_nominal, nx));
}
