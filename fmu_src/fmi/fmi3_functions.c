/* The FMI 3.0 shim (Co-Simulation and Model Exchange) over the instance
 * core: each function checks that its standard allows it in the instance's
 * mode and interface, translates its signature (Float64, Int32, Boolean as
 * bool, the out-arguments of fmi3DoStep) and maps the status.  An illegal
 * call returns fmi3Error with a message and leaves the instance as it was. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#include "core_api.h"

#define CS INST_CS
#define ME INST_ME
#define BOTH INST_BOTH

typedef InstAllowed Allowed;

/* FMI 3.0's state machine: the "Allowed Function Calls" of each state, 2.3
 * (the super state FMU State Settable; Instantiated, Initialization Mode, the
 * super state Initialized, Event Mode, Terminated), 3.2.1 (Model Exchange's
 * Continuous-Time Mode) and 4.2.1 (Co-Simulation's Step Mode, which a step
 * returning fmi3Discard does not leave: "the computation may continue").
 * The tests hold these masks against the same lists written from the
 * standard's text (tests/python/test_call_table.py). */
static const Allowed A_ANY = {BOTH, MODE_ANY}; /* FMU State Settable: every state */
static const Allowed A_ENTER_INIT = {BOTH, MODE_INSTANTIATED};
static const Allowed A_EXIT_INIT = {BOTH, MODE_INIT};
static const Allowed A_TERMINATE = {BOTH, MODE_RUNNING};
static const Allowed A_GET = {BOTH, MODE_INIT | MODE_RUNNING | MODE_TERMINATED};
static const Allowed A_SET = {BOTH, MODE_INSTANTIATED | MODE_INIT | MODE_RUNNING};
static const Allowed A_DO_STEP = {CS, MODE_CS_RUNNING};
static const Allowed A_SET_TIME = {ME, MODE_CONTINUOUS};
static const Allowed A_SET_STATES = {ME, MODE_CONTINUOUS};
/* fmi3GetContinuousStates, ...StateDerivatives, ...EventIndicators, GetNominals... */
static const Allowed A_GET_STATES = {ME, MODE_INIT | MODE_ME_RUNNING | MODE_TERMINATED};
static const Allowed A_COUNTS = {ME, MODE_INSTANTIATED | MODE_EVENT};
static const Allowed A_EVENT_MODE = {ME, MODE_CONTINUOUS};
static const Allowed A_UPDATE_DISCRETE = {ME, MODE_EVENT};
static const Allowed A_CONTINUOUS = {ME, MODE_EVENT};
static const Allowed A_COMPLETED_STEP = {ME, MODE_CONTINUOUS};
static const Allowed A_DIRECTIONAL = {BOTH, MODE_INIT | MODE_RUNNING | MODE_TERMINATED};

static const char *mode_text(InstMode m)
{
    switch (m) {
    case MODE_INSTANTIATED: return "Instantiated";
    case MODE_INIT: return "Initialization Mode";
    case MODE_STEP_COMPLETE:
    case MODE_STEP_FAILED: return "Step Mode";
    case MODE_EVENT: return "Event Mode";
    case MODE_CONTINUOUS: return "Continuous-Time Mode";
    case MODE_TERMINATED: return "Terminated";
    default: return "unknown";
    }
}

static int allowed(Instance *c, const char *fn, Allowed a) { return inst_allowed(c, fn, a, "the state", mode_text); }

#define CHECK(fn, a)                         \
    Instance *c = (Instance *)instance;      \
    if (!allowed(c, fn, a)) return fmi3Error

#define CHECK_ARRAY(fn, ptr, n)                                                                      \
    do {                                                                                             \
        if ((n) > 0 && (ptr) == NULL) {                                                              \
            inst_log_error(c, "%s: %s is NULL but %zu values were asked for", fn, #ptr, (size_t)(n)); \
            return fmi3Error;                                                                        \
        }                                                                                            \
    } while (0)

#define CHECK_SCALARS(fn, nvr, nValues)                                                                           \
    do {                                                                                                          \
        if ((nValues) != (nvr)) {                                                                                 \
            inst_log_error(c, "%s: nValues = %zu differs from nValueReferences = %zu (every variable is a scalar)", \
                           fn, (size_t)(nValues), (size_t)(nvr));                                                 \
            return fmi3Error;                                                                                     \
        }                                                                                                         \
    } while (0)

static fmi3Status status(InstStatus s)
{
    switch (s) {
    case INST_OK: return fmi3OK;
    case INST_WARNING: return fmi3Warning;
    case INST_DISCARD: return fmi3Discard;
    default: return fmi3Error;
    }
}

typedef struct {
    fmi3LogMessageCallback log;
    fmi3InstanceEnvironment env;
} Fmi3Env;

static void log_fmi3(void *env, const char *name, InstStatus s, const char *category, const char *message)
{
    (void)name;
    const Fmi3Env *e = env;
    e->log(e->env, status(s), category, message);
}

/* ---- inquiry and life cycle ------------------------------------------------------ */

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }

FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                                           const fmi3String categories[])
{
    CHECK("fmi3SetDebugLogging", A_ANY);
    CHECK_ARRAY("fmi3SetDebugLogging", categories, nCategories);
    return status(inst_set_debug_logging(c, "fmi3SetDebugLogging", loggingOn, nCategories, categories));
}

static fmi3Instance instantiate(InstKind kind, fmi3String name, fmi3String token, fmi3Boolean loggingOn,
                                int early_return, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                const char *fn)
{
    const Fmi3Env e = {log, env};
    return inst_new(kind, name, token, log ? log_fmi3 : NULL, &e, sizeof e, loggingOn, early_return, fn);
}

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                                      fmi3String resourcePath, fmi3Boolean visible,
                                                      fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                                      fmi3LogMessageCallback logMessage)
{
    (void)resourcePath, (void)visible;
    return instantiate(KIND_MODEL_EXCHANGE, instanceName, instantiationToken, loggingOn, 0, instanceEnvironment,
                       logMessage, "fmi3InstantiateModelExchange");
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables,
    fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
    fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath, (void)visible, (void)requiredIntermediateVariables, (void)intermediateUpdate;
    if (eventModeUsed || nRequiredIntermediateVariables > 0) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       eventModeUsed ? "fmi3InstantiateCoSimulation: eventModeUsed refused: hasEventMode is false"
                                     : "fmi3InstantiateCoSimulation: providesIntermediateUpdate is false: no "
                                       "intermediate variables can be required");
        return NULL;
    }
    return instantiate(KIND_CO_SIMULATION, instanceName, instantiationToken, loggingOn, earlyReturnAllowed,
                       instanceEnvironment, logMessage, "fmi3InstantiateCoSimulation");
}

FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn,
        (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU supports Co-Simulation and Model Exchange only");
    return NULL;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance instance) { inst_free((Instance *)instance); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                                   fmi3Float64 tolerance, fmi3Float64 startTime,
                                                   fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    CHECK("fmi3EnterInitializationMode", A_ENTER_INIT);
    const InstStatus s = inst_setup(c, "fmi3EnterInitializationMode", toleranceDefined, tolerance, startTime,
                                    stopTimeDefined, stopTime);
    if (s != INST_OK) return status(s);
    return status(inst_enter_init(c));
}

FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    CHECK("fmi3ExitInitializationMode", A_EXIT_INIT);
    return status(inst_exit_init(c, "fmi3ExitInitializationMode"));
}

FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    CHECK("fmi3EnterEventMode", A_EVENT_MODE);
    return status(inst_enter_event_mode(c));
}

FMI3_Export fmi3Status fmi3Terminate(fmi3Instance instance)
{
    CHECK("fmi3Terminate", A_TERMINATE);
    return status(inst_terminate(c));
}

FMI3_Export fmi3Status fmi3Reset(fmi3Instance instance)
{
    CHECK("fmi3Reset", A_ANY);
    return status(inst_reset(c));
}

/* ---- getters and setters ---------------------------------------------------------- */

FMI3_Export fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    CHECK("fmi3GetFloat64", A_GET);
    CHECK_ARRAY("fmi3GetFloat64", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3GetFloat64", values, nValues);
    CHECK_SCALARS("fmi3GetFloat64", nValueReferences, nValues);
    return status(inst_get_real(c, "fmi3GetFloat64", valueReferences, nValueReferences, values));
}

FMI3_Export fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    CHECK("fmi3SetFloat64", A_SET);
    CHECK_ARRAY("fmi3SetFloat64", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3SetFloat64", values, nValues);
    CHECK_SCALARS("fmi3SetFloat64", nValueReferences, nValues);
    return status(inst_set_real(c, "fmi3SetFloat64", valueReferences, nValueReferences, values));
}

FMI3_Export fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    CHECK("fmi3GetInt32", A_GET);
    CHECK_ARRAY("fmi3GetInt32", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3GetInt32", values, nValues);
    CHECK_SCALARS("fmi3GetInt32", nValueReferences, nValues);
    return status(inst_get_int(c, "fmi3GetInt32", valueReferences, nValueReferences, (int *)values));
}

FMI3_Export fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    CHECK("fmi3SetInt32", A_SET);
    CHECK_ARRAY("fmi3SetInt32", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3SetInt32", values, nValues);
    CHECK_SCALARS("fmi3SetInt32", nValueReferences, nValues);
    return status(inst_set_int(c, "fmi3SetInt32", valueReferences, nValueReferences, (const int *)values));
}

/* Booleans are C bool in FMI 3 and int in the core: converted a block at a time. */
#define BOOL_BLOCK 64

FMI3_Export fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    CHECK("fmi3GetBoolean", A_GET);
    CHECK_ARRAY("fmi3GetBoolean", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3GetBoolean", values, nValues);
    CHECK_SCALARS("fmi3GetBoolean", nValueReferences, nValues);
    InstStatus worst = INST_OK;
    for (size_t i = 0; i < nValueReferences; i += BOOL_BLOCK) {
        const size_t n = nValueReferences - i < BOOL_BLOCK ? nValueReferences - i : BOOL_BLOCK;
        int v[BOOL_BLOCK];
        const InstStatus s = inst_get_bool(c, "fmi3GetBoolean", valueReferences + i, n, v);
        if (s == INST_ERROR) return fmi3Error;
        if (s > worst) worst = s;
        for (size_t k = 0; k < n; ++k) values[i + k] = v[k] != 0;
    }
    return status(worst);
}

FMI3_Export fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    CHECK("fmi3SetBoolean", A_SET);
    CHECK_ARRAY("fmi3SetBoolean", valueReferences, nValueReferences);
    CHECK_ARRAY("fmi3SetBoolean", values, nValues);
    CHECK_SCALARS("fmi3SetBoolean", nValueReferences, nValues);
    if (nValueReferences > BOOL_BLOCK) {
        inst_log_error(c, "fmi3SetBoolean: at most %d values at a time (this FMU has fewer Booleans)", BOOL_BLOCK);
        return fmi3Error;
    }
    int v[BOOL_BLOCK];
    for (size_t k = 0; k < nValueReferences; ++k) v[k] = values[k] ? 1 : 0;
    return status(inst_set_bool(c, "fmi3SetBoolean", valueReferences, nValueReferences, v));
}

/* The types this FMU has no variables of: any reference is refused with what it is. */
#define NO_SUCH_GET(fn, ctype, tname)                                                                         \
    FMI3_Export fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],              \
                              size_t nValueReferences, ctype values[], size_t nValues)                        \
    {                                                                                                         \
        (void)values, (void)nValues;                                                                          \
        CHECK(#fn, A_GET);                                                                                    \
        CHECK_ARRAY(#fn, valueReferences, nValueReferences);                                                  \
        return status(inst_no_such_variables(c, #fn, tname, valueReferences, nValueReferences));              \
    }
#define NO_SUCH_SET(fn, ctype, tname)                                                                         \
    FMI3_Export fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],              \
                              size_t nValueReferences, const ctype values[], size_t nValues)                  \
    {                                                                                                         \
        (void)values, (void)nValues;                                                                          \
        CHECK(#fn, A_SET);                                                                                     \
        CHECK_ARRAY(#fn, valueReferences, nValueReferences);                                                  \
        return status(inst_no_such_variables(c, #fn, tname, valueReferences, nValueReferences));              \
    }

NO_SUCH_GET(fmi3GetFloat32, fmi3Float32, "Float32")
NO_SUCH_GET(fmi3GetInt8, fmi3Int8, "Int8")
NO_SUCH_GET(fmi3GetUInt8, fmi3UInt8, "UInt8")
NO_SUCH_GET(fmi3GetInt16, fmi3Int16, "Int16")
NO_SUCH_GET(fmi3GetUInt16, fmi3UInt16, "UInt16")
NO_SUCH_GET(fmi3GetUInt32, fmi3UInt32, "UInt32")
NO_SUCH_GET(fmi3GetInt64, fmi3Int64, "Int64")
NO_SUCH_GET(fmi3GetUInt64, fmi3UInt64, "UInt64")
NO_SUCH_GET(fmi3GetString, fmi3String, "String")
NO_SUCH_SET(fmi3SetFloat32, fmi3Float32, "Float32")
NO_SUCH_SET(fmi3SetInt8, fmi3Int8, "Int8")
NO_SUCH_SET(fmi3SetUInt8, fmi3UInt8, "UInt8")
NO_SUCH_SET(fmi3SetInt16, fmi3Int16, "Int16")
NO_SUCH_SET(fmi3SetUInt16, fmi3UInt16, "UInt16")
NO_SUCH_SET(fmi3SetUInt32, fmi3UInt32, "UInt32")
NO_SUCH_SET(fmi3SetInt64, fmi3Int64, "Int64")
NO_SUCH_SET(fmi3SetUInt64, fmi3UInt64, "UInt64")
NO_SUCH_SET(fmi3SetString, fmi3String, "String")

FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    (void)valueSizes, (void)values, (void)nValues;
    CHECK("fmi3GetBinary", A_GET);
    CHECK_ARRAY("fmi3GetBinary", valueReferences, nValueReferences);
    return status(inst_no_such_variables(c, "fmi3GetBinary", "Binary", valueReferences, nValueReferences));
}

FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[],
                                     size_t nValues)
{
    (void)valueSizes, (void)values, (void)nValues;
    CHECK("fmi3SetBinary", A_SET);
    CHECK_ARRAY("fmi3SetBinary", valueReferences, nValueReferences);
    return status(inst_no_such_variables(c, "fmi3SetBinary", "Binary", valueReferences, nValueReferences));
}

FMI3_Export fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, fmi3Clock values[])
{
    (void)values;
    CHECK("fmi3GetClock", A_ANY);
    CHECK_ARRAY("fmi3GetClock", valueReferences, nValueReferences);
    return status(inst_no_such_variables(c, "fmi3GetClock", "Clock", valueReferences, nValueReferences));
}

FMI3_Export fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Clock values[])
{
    (void)values;
    CHECK("fmi3SetClock", A_ANY);
    CHECK_ARRAY("fmi3SetClock", valueReferences, nValueReferences);
    return status(inst_no_such_variables(c, "fmi3SetClock", "Clock", valueReferences, nValueReferences));
}

/* ---- dependencies, states and derivatives --------------------------------------------- */

static fmi3Status not_provided(Instance *c, const char *fn, const char *why)
{
    inst_log_error(c, "%s: %s", fn, why);
    return fmi3Error;
}

FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                                           size_t *nDependencies)
{
    (void)valueReference, (void)nDependencies;
    CHECK("fmi3GetNumberOfVariableDependencies", A_ANY);
    return not_provided(c, "fmi3GetNumberOfVariableDependencies",
                        "providesPerElementDependencies is false: the dependencies are in ModelStructure");
}

FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                                   size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                                   size_t elementIndicesOfIndependents[],
                                                   fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents,
        (void)dependencyKinds, (void)nDependencies;
    CHECK("fmi3GetVariableDependencies", A_ANY);
    return not_provided(c, "fmi3GetVariableDependencies",
                        "providesPerElementDependencies is false: the dependencies are in ModelStructure");
}

FMI3_Export fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    CHECK("fmi3GetFMUState", A_ANY);
    return status(inst_get_state(c, "fmi3GetFMUState", FMUState));
}

FMI3_Export fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    CHECK("fmi3SetFMUState", A_ANY);
    return status(inst_set_state(c, "fmi3SetFMUState", FMUState));
}

FMI3_Export fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    CHECK("fmi3FreeFMUState", A_ANY);
    return status(inst_free_state(c, "fmi3FreeFMUState", FMUState));
}

FMI3_Export fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    CHECK("fmi3SerializedFMUStateSize", A_ANY);
    return status(inst_serialized_size(c, "fmi3SerializedFMUStateSize", FMUState, size));
}

FMI3_Export fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                             size_t size)
{
    CHECK("fmi3SerializeFMUState", A_ANY);
    return status(inst_serialize(c, "fmi3SerializeFMUState", FMUState, serializedState, size));
}

FMI3_Export fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                               fmi3FMUState *FMUState)
{
    CHECK("fmi3DeserializeFMUState", A_ANY);
    return status(inst_deserialize(c, "fmi3DeserializeFMUState", serializedState, size, FMUState));
}

FMI3_Export fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                                    fmi3Float64 sensitivity[], size_t nSensitivity)
{
    CHECK("fmi3GetDirectionalDerivative", A_DIRECTIONAL);
    CHECK_ARRAY("fmi3GetDirectionalDerivative", unknowns, nUnknowns);
    CHECK_ARRAY("fmi3GetDirectionalDerivative", knowns, nKnowns);
    CHECK_ARRAY("fmi3GetDirectionalDerivative", seed, nSeed);
    CHECK_ARRAY("fmi3GetDirectionalDerivative", sensitivity, nSensitivity);
    if (nSeed != nKnowns || nSensitivity != nUnknowns) {
        inst_log_error(c, "fmi3GetDirectionalDerivative: nSeed = %zu and nSensitivity = %zu must equal nKnowns = %zu and "
                          "nUnknowns = %zu (every variable is a scalar)", nSeed, nSensitivity, nKnowns, nUnknowns);
        return fmi3Error;
    }
    return status(inst_directional_derivative(c, "fmi3GetDirectionalDerivative", unknowns, nUnknowns, knowns, nKnowns,
                                              seed, sensitivity));
}

FMI3_Export fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                                const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                                size_t nSensitivity)
{
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity,
        (void)nSensitivity;
    CHECK("fmi3GetAdjointDerivative", A_ANY);
    return not_provided(c, "fmi3GetAdjointDerivative",
                        "providesAdjointDerivatives is false (fmi3GetDirectionalDerivative gives the same partials)");
}

/* ---- configuration and clocks: not used by this FMU ----------------------------------- */

FMI3_Export fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    CHECK("fmi3EnterConfigurationMode", A_ANY);
    return not_provided(c, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
}

FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    CHECK("fmi3ExitConfigurationMode", A_ANY);
    return not_provided(c, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
}

#define NO_CLOCKS "this FMU has no clocks"

FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences, fmi3Float64 intervals[],
                                              fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences, (void)nValueReferences, (void)intervals, (void)qualifiers;
    CHECK("fmi3GetIntervalDecimal", A_ANY);
    return not_provided(c, "fmi3GetIntervalDecimal", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                               fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions, (void)qualifiers;
    CHECK("fmi3GetIntervalFraction", A_ANY);
    return not_provided(c, "fmi3GetIntervalFraction", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    CHECK("fmi3GetShiftDecimal", A_ANY);
    return not_provided(c, "fmi3GetShiftDecimal", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                            size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    CHECK("fmi3GetShiftFraction", A_ANY);
    return not_provided(c, "fmi3GetShiftFraction", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences, (void)nValueReferences, (void)intervals;
    CHECK("fmi3SetIntervalDecimal", A_ANY);
    return not_provided(c, "fmi3SetIntervalDecimal", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences, const fmi3UInt64 counters[],
                                               const fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    CHECK("fmi3SetIntervalFraction", A_ANY);
    return not_provided(c, "fmi3SetIntervalFraction", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    CHECK("fmi3SetShiftDecimal", A_ANY);
    return not_provided(c, "fmi3SetShiftDecimal", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                            size_t nValueReferences, const fmi3UInt64 counters[],
                                            const fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    CHECK("fmi3SetShiftFraction", A_ANY);
    return not_provided(c, "fmi3SetShiftFraction", NO_CLOCKS);
}

FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    CHECK("fmi3EvaluateDiscreteStates", A_ANY);
    return not_provided(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false");
}

FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                                fmi3Boolean *terminateSimulation,
                                                fmi3Boolean *nominalsOfContinuousStatesChanged,
                                                fmi3Boolean *valuesOfContinuousStatesChanged,
                                                fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    CHECK("fmi3UpdateDiscreteStates", A_UPDATE_DISCRETE);
    int changed, nominals_changed, terminate, next_defined;
    double next;
    const InstStatus s = inst_update_discrete(c, &changed, &nominals_changed, &terminate, &next_defined, &next);
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = false;
    if (terminateSimulation) *terminateSimulation = terminate != 0;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = nominals_changed != 0;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = changed != 0;
    if (nextEventTimeDefined) *nextEventTimeDefined = next_defined != 0;
    if (nextEventTime) *nextEventTime = next;
    return status(s);
}

/* ---- Model Exchange ------------------------------------------------------------------ */

FMI3_Export fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    CHECK("fmi3EnterContinuousTimeMode", A_CONTINUOUS);
    return status(inst_enter_continuous(c));
}

FMI3_Export fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK("fmi3CompletedIntegratorStep", A_COMPLETED_STEP);
    CHECK_ARRAY("fmi3CompletedIntegratorStep", enterEventMode, 1);
    CHECK_ARRAY("fmi3CompletedIntegratorStep", terminateSimulation, 1);
    int event, terminate;
    const InstStatus s = inst_completed_integrator_step(c, &event, &terminate);
    *enterEventMode = event != 0;
    *terminateSimulation = terminate != 0;
    return status(s);
}

FMI3_Export fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    CHECK("fmi3SetTime", A_SET_TIME);
    return status(inst_set_time(c, time));
}

FMI3_Export fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                               size_t nContinuousStates)
{
    CHECK("fmi3SetContinuousStates", A_SET_STATES);
    CHECK_ARRAY("fmi3SetContinuousStates", continuousStates, nContinuousStates);
    return status(inst_set_states(c, "fmi3SetContinuousStates", continuousStates, nContinuousStates));
}

FMI3_Export fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                                         size_t nContinuousStates)
{
    CHECK("fmi3GetContinuousStateDerivatives", A_GET_STATES);
    CHECK_ARRAY("fmi3GetContinuousStateDerivatives", derivatives, nContinuousStates);
    return status(inst_get_derivatives(c, "fmi3GetContinuousStateDerivatives", derivatives, nContinuousStates));
}

FMI3_Export fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                              size_t nEventIndicators)
{
    CHECK("fmi3GetEventIndicators", A_GET_STATES);
    CHECK_ARRAY("fmi3GetEventIndicators", eventIndicators, nEventIndicators);
    return status(inst_get_event_indicators(c, "fmi3GetEventIndicators", eventIndicators, nEventIndicators));
}

FMI3_Export fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                               size_t nContinuousStates)
{
    CHECK("fmi3GetContinuousStates", A_GET_STATES);
    CHECK_ARRAY("fmi3GetContinuousStates", continuousStates, nContinuousStates);
    return status(inst_get_states(c, "fmi3GetContinuousStates", continuousStates, nContinuousStates));
}

FMI3_Export fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                                         size_t nContinuousStates)
{
    CHECK("fmi3GetNominalsOfContinuousStates", A_GET_STATES);
    CHECK_ARRAY("fmi3GetNominalsOfContinuousStates", nominals, nContinuousStates);
    return status(inst_get_nominals(c, "fmi3GetNominalsOfContinuousStates", nominals, nContinuousStates));
}

FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    CHECK("fmi3GetNumberOfEventIndicators", A_COUNTS);
    CHECK_ARRAY("fmi3GetNumberOfEventIndicators", nEventIndicators, 1);
    *nEventIndicators = inst_number_of_event_indicators();
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    CHECK("fmi3GetNumberOfContinuousStates", A_COUNTS);
    CHECK_ARRAY("fmi3GetNumberOfContinuousStates", nContinuousStates, 1);
    *nContinuousStates = inst_number_of_states();
    return fmi3OK;
}

/* ---- Co-Simulation ------------------------------------------------------------------- */

FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    CHECK("fmi3EnterStepMode", A_ANY);
    return not_provided(c, "fmi3EnterStepMode", "hasEventMode is false: the instance is in Step Mode after "
                                                "fmi3ExitInitializationMode");
}

FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                                size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                                size_t nValues)
{
    (void)valueReferences, (void)nValueReferences, (void)orders, (void)values, (void)nValues;
    CHECK("fmi3GetOutputDerivatives", A_ANY);
    return not_provided(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

FMI3_Export fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                  fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                  fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                                  fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK("fmi3DoStep", A_DO_STEP);
    CHECK_ARRAY("fmi3DoStep", eventHandlingNeeded, 1);
    CHECK_ARRAY("fmi3DoStep", terminateSimulation, 1);
    CHECK_ARRAY("fmi3DoStep", earlyReturn, 1);
    CHECK_ARRAY("fmi3DoStep", lastSuccessfulTime, 1);
    InstStepResult r;
    const InstStatus s = inst_do_step(c, "fmi3DoStep", currentCommunicationPoint, communicationStepSize, &r);
    *eventHandlingNeeded = false;
    *terminateSimulation = r.terminate != 0;
    *earlyReturn = r.early_return != 0;
    *lastSuccessfulTime = r.last_successful_time;
    return status(s);
}

/* ---- Scheduled Execution: not provided --------------------------------------------------- */

FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                                  fmi3Float64 activationTime)
{
    (void)clockReference, (void)activationTime;
    CHECK("fmi3ActivateModelPartition", A_ANY);
    return not_provided(c, "fmi3ActivateModelPartition", "this FMU supports Co-Simulation and Model Exchange only");
}
