/* Writes an FMU's interface from its one variable table (the binding's
 * MODEL_VARIABLES), with the capabilities and log categories the runtime
 * uses (core_api.h), so that what the binary does and what its
 * model descriptions declare cannot drift apart:
 *
 *   gen_model_description token OUT.c    the interface token as C (INST_TOKEN)
 *   gen_model_description fmi2 OUT.xml   FMI 2.0, Co-Simulation and Model Exchange
 *   gen_model_description fmi3 OUT.xml   FMI 3.0, Co-Simulation and Model Exchange
 *   gen_model_description html OUT.html  documentation/index.html of both FMU files
 *
 * The token is a hash of what a tool can rely on: every variable's
 * reference, name, type, causality, variability, unit, start, range and
 * dependencies, and the layout of the saved state.  It changes when the
 * interface does, not when a comment in a source file does. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "core_api.h"
#include "instance_state.h"
#include "model_api.h"

#ifndef MODEL_VERSION
#define MODEL_VERSION "0.0.0"
#endif

static const VarInfo VARS[] = {MODEL_VARIABLES(VAR_INFO)};
#define NVARS (sizeof VARS / sizeof VARS[0])
static const UnitInfo UNITS[] = {MODEL_UNITS(UNIT_INFO)};
#define NUNITS (sizeof UNITS / sizeof UNITS[0])
#define LOG_ROW(id, name, description) {name, description},
static const struct {
    const char *name, *description;
} LOGS[] = {INST_LOG_CATEGORIES(LOG_ROW)};
#define NLOGS (sizeof LOGS / sizeof LOGS[0])

/* ---- the token -------------------------------------------------------------------- */

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

static void hash_text(uint64_t h[2], const char *text)
{
    h[0] = fnv(h[0], text, strlen(text) + 1);
    h[1] = fnv(h[1], text, strlen(text) + 1);
}

static void token(char out[40])
{
    uint64_t h[2] = {1469598103934665603ull, 0x84222325cbf29ce4ull};
    char row[512];
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VARS[i];
        snprintf(row, sizeof row, "%u|%s|%d|%d|%d|%d|%d|%zu|%s|%.17g|%d|%u|%u", v->vr, v->name, v->type, v->causality,
                 v->variability, v->initial, v->group, v->offset, v->unit, v->start, v->range, v->dep, v->der);
        hash_text(h, row);
    }
    snprintf(row, sizeof row, "%s|%zu|%u|%d|%d", MODEL_IDENTIFIER, sizeof(DynState), BLOB_FORMAT, MODEL_NSTATES,
             MODEL_NEVENT_INDICATORS);
    hash_text(h, row);
    snprintf(out, 40, "{%08x-%04x-%04x-%04x-%012llx}", (unsigned)(h[0] >> 32), (unsigned)(h[0] >> 16) & 0xffffu,
             (unsigned)h[0] & 0xffffu, (unsigned)(h[1] >> 48), (unsigned long long)(h[1] & 0xffffffffffffull));
}

/* ---- shared helpers ------------------------------------------------------------------ */

/* The nominals of the continuous states at the default parameters (the
 * binding's own model_nominals, which the runtime returns). */
static double NOMINALS[MODEL_NSTATES > 0 ? MODEL_NSTATES : 1];

static int default_nominals(void)
{
    ModelParams p;
    memset(&p, 0, sizeof p);
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VARS[i];
        if (v->causality != VC_PARAMETER || v->group != VG_MODEL) continue;
        char *a = (char *)&p + v->offset;
        if (v->type == VT_REAL) *(double *)a = v->start;
        else *(int *)a = (int)v->start;
    }
    Model m;
    char msg[1024];
    if (model_build(&p, &m, msg, sizeof msg) != 0) {
        fprintf(stderr, "the default parameters do not build the model: %s\n", msg);
        return -1;
    }
    model_nominals(&m, NOMINALS);
    return 0;
}

/* The closed bounds of a parameter's range, declared as min and max (an
 * open bound, like the (0, inf) of a length, is not declared). */
static void range_bounds(VarRange r, int *has_min, double *min, int *has_max, double *max)
{
    *has_min = *has_max = 0;
    switch (r) {
    case RANGE_NONNEGATIVE: case RANGE_STEP_LIMIT: *has_min = 1, *min = 0.0; break;
    case RANGE_AT_LEAST_ONE: *has_min = 1, *min = 1.0; break;
    case RANGE_FRACTION: *has_min = *has_max = 1, *min = 0.0, *max = 1.0; break;
    case RANGE_COUNT: *has_min = *has_max = 1, *min = 1.0, *max = 2147483647.0; break;
    case RANGE_BDF_ORDER: *has_min = *has_max = 1, *min = 1.0, *max = 5.0; break;
    case RANGE_DEFORMATION: *has_min = *has_max = 1, *min = 0.0, *max = 2.0; break;
    case RANGE_MAX_STEPS: *has_min = *has_max = 1, *min = 1.0, *max = SOLVER_MAX_STEPS_LIMIT; break;
    case RANGE_FAIL_COUNT: *has_min = *has_max = 1, *min = 1.0, *max = SOLVER_MAX_FAILS_LIMIT; break;
    default: break;
    }
}

/* min, max and nominal attributes of a variable, as either standard writes them. */
static void put_bounds(FILE *f, const VarInfo *v)
{
    if (v->causality == VC_PARAMETER && v->type != VT_BOOLEAN) {
        int has_min, has_max;
        double min, max;
        range_bounds(v->range, &has_min, &min, &has_max, &max);
        if (v->type == VT_REAL) {
            if (has_min) fprintf(f, " min=\"%.17g\"", min);
            if (has_max) fprintf(f, " max=\"%.17g\"", max);
        } else {
            if (has_min) fprintf(f, " min=\"%d\"", (int)min);
            if (has_max) fprintf(f, " max=\"%d\"", (int)max);
        }
    }
    if (v->group == VG_STATE) fprintf(f, " nominal=\"%.17g\"", NOMINALS[v->offset]);
}

static void put_escaped(FILE *f, const char *s)
{
    for (; *s; ++s) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
    }
}

static const char *causality(const VarInfo *v)
{
    static const char *const t[] = {"input", "output", "parameter", "local"};
    return t[v->causality];
}

static const char *variability(const VarInfo *v)
{
    static const char *const t[] = {"continuous", "discrete", "fixed"};
    return t[v->variability];
}

/* Declared type name for a unit: "Type_" followed by the unit with '/' and
 * '.' spelt out. */
static void type_for_unit(const char *unit, char *out, size_t n)
{
    if (strcmp(unit, "1") == 0) {
        snprintf(out, n, "Type_dimensionless");
        return;
    }
    size_t k = (size_t)snprintf(out, n, "Type_");
    for (const char *p = unit; *p && k + 6 < n; ++p) {
        if (*p == '/') k += (size_t)snprintf(out + k, n - k, "_per_");
        else if (*p == '.') out[k++] = '_';
        else out[k++] = *p;
    }
    out[k] = '\0';
}

static void put_base_unit(FILE *f, const UnitInfo *u)
{
    fputs("      <BaseUnit", f);
    if (u->kg) fprintf(f, " kg=\"%d\"", u->kg);
    if (u->m) fprintf(f, " m=\"%d\"", u->m);
    if (u->s) fprintf(f, " s=\"%d\"", u->s);
    if (u->A) fprintf(f, " A=\"%d\"", u->A);
    if (u->rad) fprintf(f, " rad=\"%d\"", u->rad);
    fputs("/>\n", f);
}

/* The parts both standards write alike. */
static void put_unit_definitions(FILE *f)
{
    fprintf(f, "  <UnitDefinitions>\n");
    for (size_t u = 0; u < NUNITS; ++u) {
        fprintf(f, "    <Unit name=\"%s\">\n", UNITS[u].name);
        put_base_unit(f, &UNITS[u]);
        fprintf(f, "    </Unit>\n");
    }
}

static void put_log_categories_and_experiment(FILE *f)
{
    fprintf(f, "  <LogCategories>\n");
    for (size_t k = 0; k < NLOGS; ++k)
        fprintf(f, "    <Category name=\"%s\" description=\"%s\"/>\n", LOGS[k].name, LOGS[k].description);
    fprintf(f, "  </LogCategories>\n");
    fprintf(f, "  <DefaultExperiment startTime=\"%g\" stopTime=\"%g\" tolerance=\"%g\" stepSize=\"%g\"/>\n",
            MODEL_DEFAULT_START, MODEL_DEFAULT_STOP, MODEL_DEFAULT_TOLERANCE, MODEL_DEFAULT_STEP);
}

static int is_unknown_output(const VarInfo *v) { return v->causality == VC_OUTPUT; }
static int is_state(const VarInfo *v)
{
    for (size_t i = 0; i < NVARS; ++i)
        if (VARS[i].group == VG_DERIVATIVE && VARS[i].der == v->vr) return 1;
    return 0;
}
static int is_derivative(const VarInfo *v) { return v->group == VG_DERIVATIVE; }

/* The variable a dependency bit stands for: the k-th input, or the state
 * with index k (the state whose derivative has field k). */
static const VarInfo *dependency(unsigned bit)
{
    if (bit < 8) {
        unsigned k = 0;
        for (size_t i = 0; i < NVARS; ++i)
            if (VARS[i].causality == VC_INPUT && k++ == bit) return &VARS[i];
        return NULL;
    }
    for (size_t i = 0; i < NVARS; ++i)
        if (VARS[i].group == VG_DERIVATIVE && VARS[i].offset == bit - 8)
            for (size_t j = 0; j < NVARS; ++j)
                if (VARS[j].vr == VARS[i].der) return &VARS[j];
    return NULL;
}

static size_t index_of(const VarInfo *v) { return (size_t)(v - VARS) + 1; }

/* ---- FMI 2.0 ------------------------------------------------------------------------- */

/* The C files of a source FMU (sources/, FMI 2.0.4 2.3 and 3.0 2.5), as the
 * build lists them: one per line of a file. */
#define MAX_SOURCE_FILES 128
typedef struct {
    char name[MAX_SOURCE_FILES][96];
    size_t n;
} SourceList;

static int read_sources(const char *path, SourceList *list)
{
    list->n = 0;
    FILE *f = fopen(path, "r");
    if (!f) return perror(path), -1;
    char line[256];
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0]) continue;
        if (list->n == MAX_SOURCE_FILES || strlen(line) >= sizeof list->name[0]) {
            fprintf(stderr, "%s: more than %d files or a name of 96 characters or more\n", path, MAX_SOURCE_FILES);
            fclose(f);
            return -1;
        }
        strcpy(list->name[list->n++], line);
    }
    return fclose(f) == 0 ? 0 : -1;
}

static void fmi2_capabilities(FILE *f, const char *kind, const SourceList *sources)
{
    fprintf(f, "  <%s modelIdentifier=\"%s\" needsExecutionTool=\"false\"\n", kind, MODEL_IDENTIFIER);
    if (strcmp(kind, "CoSimulation") == 0)
        fprintf(f, "    canHandleVariableCommunicationStepSize=\"%s\" canInterpolateInputs=\"false\"\n"
                   "    maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\"\n",
                INST_CAN_HANDLE_VARIABLE_STEP ? "true" : "false");
    else
        fprintf(f, "    completedIntegratorStepNotNeeded=\"%s\"\n", INST_NEEDS_COMPLETED_INTEGRATOR_STEP ? "false" : "true");
    fprintf(f, "    canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\"\n"
               "    canGetAndSetFMUstate=\"%s\" canSerializeFMUstate=\"%s\"\n"
               "    providesDirectionalDerivative=\"%s\"",
            INST_CAN_GET_SET_STATE ? "true" : "false", INST_CAN_SERIALIZE_STATE ? "true" : "false",
            INST_PROVIDES_DIRECTIONAL_DERIVATIVES ? "true" : "false");
    if (sources->n == 0) {
        fputs("/>\n", f);
        return;
    }
    fputs(">\n    <SourceFiles>\n", f);
    for (size_t i = 0; i < sources->n; ++i) fprintf(f, "      <File name=\"%s\"/>\n", sources->name[i]);
    fprintf(f, "    </SourceFiles>\n  </%s>\n", kind);
}

static void fmi2_dependencies(FILE *f, unsigned dep)
{
    fputs(" dependencies=\"", f);
    int first = 1;
    for (unsigned b = 0; b < 32; ++b)
        if (dep & (1u << b)) {
            const VarInfo *d = dependency(b);
            if (!d) continue;
            fprintf(f, first ? "%zu" : " %zu", index_of(d));
            first = 0;
        }
    fputs("\"", f);
}

static int write_fmi2(FILE *f, const char *tok, const SourceList *sources)
{
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f, "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"%s\" guid=\"%s\"\n  description=\"", MODEL_NAME, tok);
    put_escaped(f, MODEL_DESCRIPTION);
    fprintf(f, "\"\n  version=\"%s\" generationTool=\"deasim gen_model_description\"\n"
               "  variableNamingConvention=\"structured\" numberOfEventIndicators=\"%d\">\n",
            MODEL_VERSION, MODEL_NEVENT_INDICATORS);
    fmi2_capabilities(f, "ModelExchange", sources);
    fmi2_capabilities(f, "CoSimulation", sources);
    put_unit_definitions(f);
    fprintf(f, "  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for (size_t u = 0; u < NUNITS; ++u) {
        char tname[64];
        type_for_unit(UNITS[u].name, tname, sizeof tname);
        fprintf(f, "    <SimpleType name=\"%s\">\n      <Real unit=\"%s\"/>\n    </SimpleType>\n", tname, UNITS[u].name);
    }
    fprintf(f, "  </TypeDefinitions>\n");
    put_log_categories_and_experiment(f);
    fprintf(f, "  <ModelVariables>\n");
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VARS[i];
        fprintf(f, "    <!-- index %zu -->\n    <ScalarVariable name=\"%s\" valueReference=\"%u\" causality=\"%s\" "
                   "variability=\"%s\"%s\n      description=\"",
                i + 1, v->name, v->vr, causality(v), variability(v),
                v->causality == VC_LOCAL ? " initial=\"calculated\"" : "");
        put_escaped(f, v->description);
        fputs("\">\n", f);
        const int has_start = v->causality == VC_INPUT || v->causality == VC_PARAMETER;
        if (v->type == VT_REAL) {
            char tname[64];
            type_for_unit(v->unit, tname, sizeof tname);
            fprintf(f, "      <Real declaredType=\"%s\" unit=\"%s\"", tname, v->unit);
            put_bounds(f, v);
            if (has_start) fprintf(f, " start=\"%.17g\"", v->start);
            if (is_derivative(v))
                for (size_t j = 0; j < NVARS; ++j)
                    if (VARS[j].vr == v->der) fprintf(f, " derivative=\"%zu\"", j + 1);
            fputs("/>\n", f);
        } else if (v->type == VT_INTEGER) {
            fputs("      <Integer", f);
            put_bounds(f, v);
            if (has_start) fprintf(f, " start=\"%d\"", (int)v->start);
            fputs("/>\n", f);
        } else {
            fprintf(f, "      <Boolean start=\"%s\"/>\n", v->start != 0.0 ? "true" : "false");
        }
        fputs("    </ScalarVariable>\n", f);
    }
    fprintf(f, "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for (size_t i = 0; i < NVARS; ++i)
        if (is_unknown_output(&VARS[i])) {
            fprintf(f, "      <Unknown index=\"%zu\"", i + 1);
            fmi2_dependencies(f, VARS[i].dep);
            fputs("/>\n", f);
        }
    fprintf(f, "    </Outputs>\n    <Derivatives>\n");
    for (size_t i = 0; i < NVARS; ++i)
        if (is_derivative(&VARS[i])) {
            fprintf(f, "      <Unknown index=\"%zu\"", i + 1);
            fmi2_dependencies(f, VARS[i].dep);
            fputs("/>\n", f);
        }
    /* at initialisation the unknowns depend on the inputs and on parameters:
     * no dependencies attribute means "on all knowns" */
    fprintf(f, "    </Derivatives>\n    <InitialUnknowns>\n");
    for (size_t i = 0; i < NVARS; ++i)
        if (is_unknown_output(&VARS[i]) || is_state(&VARS[i]) || is_derivative(&VARS[i]))
            fprintf(f, "      <Unknown index=\"%zu\"/>\n", i + 1);
    fprintf(f, "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    return 0;
}

/* ---- FMI 3.0 ------------------------------------------------------------------------ */

#define TIME_VR 0u /* the independent variable of FMI 3 */

static void fmi3_capabilities(FILE *f, const char *kind)
{
    fprintf(f, "  <%s modelIdentifier=\"%s\" needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\"\n"
               "    canGetAndSetFMUState=\"%s\" canSerializeFMUState=\"%s\" providesDirectionalDerivatives=\"%s\"\n"
               "    providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\"",
            kind, MODEL_IDENTIFIER, INST_CAN_GET_SET_STATE ? "true" : "false", INST_CAN_SERIALIZE_STATE ? "true" : "false",
            INST_PROVIDES_DIRECTIONAL_DERIVATIVES ? "true" : "false");
    if (strcmp(kind, "CoSimulation") == 0)
        fprintf(f, "\n    canHandleVariableCommunicationStepSize=\"%s\" maxOutputDerivativeOrder=\"0\"\n"
                   "    providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"%s\"\n"
                   "    canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\"/>\n",
                INST_CAN_HANDLE_VARIABLE_STEP ? "true" : "false",
                INST_CAN_RETURN_EARLY && MODEL_NROOTS > MODEL_NEVENT_ROOTS ? "true" : "false");
    else
        fprintf(f, "\n    needsCompletedIntegratorStep=\"%s\" providesEvaluateDiscreteStates=\"false\"/>\n",
                INST_NEEDS_COMPLETED_INTEGRATOR_STEP ? "true" : "false");
}

static void fmi3_dependencies(FILE *f, unsigned dep)
{
    fputs(" dependencies=\"", f);
    int n = 0;
    for (unsigned b = 0; b < 32; ++b)
        if (dep & (1u << b)) {
            const VarInfo *d = dependency(b);
            if (!d) continue;
            fprintf(f, n ? " %u" : "%u", d->vr);
            ++n;
        }
    fputs("\" dependenciesKind=\"", f);
    for (int k = 0; k < n; ++k) fputs(k ? " dependent" : "dependent", f);
    fputs("\"", f);
}

static int write_fmi3(FILE *f, const char *tok)
{
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f, "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"%s\" instantiationToken=\"%s\"\n  description=\"",
            MODEL_NAME, tok);
    put_escaped(f, MODEL_DESCRIPTION);
    fprintf(f, "\"\n  version=\"%s\" generationTool=\"deasim gen_model_description\"\n"
               "  variableNamingConvention=\"structured\">\n",
            MODEL_VERSION);
    fmi3_capabilities(f, "ModelExchange");
    fmi3_capabilities(f, "CoSimulation");
    put_unit_definitions(f);
    fprintf(f, "  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for (size_t u = 0; u < NUNITS; ++u) {
        char tname[64];
        type_for_unit(UNITS[u].name, tname, sizeof tname);
        fprintf(f, "    <Float64Type name=\"%s\" unit=\"%s\"/>\n", tname, UNITS[u].name);
    }
    fprintf(f, "  </TypeDefinitions>\n");
    put_log_categories_and_experiment(f);
    fprintf(f, "  <ModelVariables>\n");
    fprintf(f, "    <Float64 name=\"time\" valueReference=\"%u\" causality=\"independent\" variability=\"continuous\""
               " declaredType=\"Type_s\" description=\"Simulation time\"/>\n",
            TIME_VR);
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VARS[i];
        const char *element = v->type == VT_REAL ? "Float64" : v->type == VT_INTEGER ? "Int32" : "Boolean";
        fprintf(f, "    <%s name=\"%s\" valueReference=\"%u\" causality=\"%s\" variability=\"%s\"", element, v->name,
                v->vr, causality(v), variability(v));
        if (v->causality == VC_LOCAL || v->causality == VC_OUTPUT) fputs(" initial=\"calculated\"", f);
        if (v->type == VT_REAL) {
            char tname[64];
            type_for_unit(v->unit, tname, sizeof tname);
            fprintf(f, " declaredType=\"%s\"", tname);
        }
        put_bounds(f, v);
        const int has_start = v->causality == VC_INPUT || v->causality == VC_PARAMETER;
        if (has_start) {
            if (v->type == VT_REAL) fprintf(f, " start=\"%.17g\"", v->start);
            else if (v->type == VT_INTEGER) fprintf(f, " start=\"%d\"", (int)v->start);
            else fprintf(f, " start=\"%s\"", v->start != 0.0 ? "true" : "false");
        }
        if (is_derivative(v)) fprintf(f, " derivative=\"%u\"", v->der);
        fputs("\n      description=\"", f);
        put_escaped(f, v->description);
        fputs("\"/>\n", f);
    }
    fprintf(f, "  </ModelVariables>\n  <ModelStructure>\n");
    for (size_t i = 0; i < NVARS; ++i)
        if (is_unknown_output(&VARS[i])) {
            fprintf(f, "    <Output valueReference=\"%u\"", VARS[i].vr);
            fmi3_dependencies(f, VARS[i].dep);
            fputs("/>\n", f);
        }
    for (size_t i = 0; i < NVARS; ++i)
        if (is_derivative(&VARS[i])) {
            fprintf(f, "    <ContinuousStateDerivative valueReference=\"%u\"", VARS[i].vr);
            fmi3_dependencies(f, VARS[i].dep);
            fputs("/>\n", f);
        }
    for (size_t i = 0; i < NVARS; ++i)
        if (is_unknown_output(&VARS[i]) || is_state(&VARS[i]) || is_derivative(&VARS[i]))
            fprintf(f, "    <InitialUnknown valueReference=\"%u\"/>\n", VARS[i].vr);
    /* FMI 3 names its event indicators: the table's INDICATOR rows */
    for (size_t i = 0; i < NVARS; ++i)
        if (VARS[i].group == VG_INDICATOR) fprintf(f, "    <EventIndicator valueReference=\"%u\"/>\n", VARS[i].vr);
    fprintf(f, "  </ModelStructure>\n</fmiModelDescription>\n");
    return 0;
}

/* documentation/index.html (FMI 2.0.4 2.2.10 and FMI 3.0 2.5: the FMU's
 * documentation, index.html its entry point): every variable of the table. */
static int write_html(FILE *f, const char *tok)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>", f);
    put_escaped(f, MODEL_NAME);
    fputs("</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
          "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}</style></head><body>\n<h1>", f);
    put_escaped(f, MODEL_NAME);
    fprintf(f, " %s</h1>\n<p>", MODEL_VERSION);
    put_escaped(f, MODEL_DESCRIPTION);
    fprintf(f, "</p>\n<p>Instantiation token (FMI 2 GUID) %s. Licences: <a href=\"licenses/\">licenses/</a>."
               " Default experiment: %g to %g s, step %g s, tolerance %g.</p>\n",
            tok, MODEL_DEFAULT_START, MODEL_DEFAULT_STOP, MODEL_DEFAULT_STEP, MODEL_DEFAULT_TOLERANCE);
    fputs("<table>\n<tr><th>value reference</th><th>name</th><th>causality</th><th>variability</th>"
          "<th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n", f);
    static const char *const TYPES[] = {"Real", "Integer", "Boolean"};
    for (size_t i = 0; i < NVARS; ++i) {
        const VarInfo *v = &VARS[i];
        fprintf(f, "<tr><td>%u</td><td>", v->vr);
        put_escaped(f, v->name);
        fprintf(f, "</td><td>%s</td><td>%s</td><td>%s</td><td>", causality(v), variability(v), TYPES[v->type]);
        put_escaped(f, v->unit);
        if (v->causality == VC_INPUT || v->causality == VC_PARAMETER) fprintf(f, "</td><td>%.17g</td><td>", v->start);
        else fputs("</td><td></td><td>", f);
        put_escaped(f, v->description);
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n<h2>Log categories</h2>\n<ul>\n", f);
    for (size_t i = 0; i < NLOGS; ++i) {
        fprintf(f, "<li><code>%s</code>: ", LOGS[i].name);
        put_escaped(f, LOGS[i].description);
        fputs("</li>\n", f);
    }
    fputs("</ul>\n</body></html>\n", f);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3 || argc > 4 || (strcmp(argv[1], "token") && strcmp(argv[1], "fmi2") && strcmp(argv[1], "fmi3") &&
                                 strcmp(argv[1], "html"))) {
        fprintf(stderr, "usage: %s token|fmi2|fmi3|html OUTPUT [SOURCES.txt: the source FMU's C files, fmi2]\n",
                argv[0]);
        return 2;
    }
    static SourceList sources; /* (large: not on the stack) */
    if (argc == 4 && read_sources(argv[3], &sources) != 0) return 1;
    for (size_t i = 1; i < NVARS; ++i)
        if (VARS[i].vr <= VARS[i - 1].vr || VARS[i].vr == TIME_VR) {
            fprintf(stderr, "the variable table: value references must increase from 1 (%s)\n", VARS[i].name);
            return 1;
        }
    /* a real's declared type is its unit's, defined from MODEL_UNITS */
    for (size_t i = 0; i < NVARS; ++i) {
        if (VARS[i].type != VT_REAL) continue;
        int defined = 0;
        for (size_t u = 0; u < NUNITS; ++u) defined |= strcmp(UNITS[u].name, VARS[i].unit) == 0;
        if (!defined) {
            fprintf(stderr, "the variable table: %s has the unit \"%s\", which MODEL_UNITS does not define "
                            "(a dimensionless real is \"1\", defined as U(\"1\", 0, 0, 0, 0, 0))\n",
                    VARS[i].name, VARS[i].unit);
            return 1;
        }
    }
    size_t indicators = 0;
    for (size_t i = 0; i < NVARS; ++i) indicators += VARS[i].group == VG_INDICATOR;
    if (indicators != MODEL_NEVENT_INDICATORS) {
        fprintf(stderr, "the variable table names %zu event indicators, the model has %d\n", indicators,
                MODEL_NEVENT_INDICATORS);
        return 1;
    }
    if (default_nominals() != 0) return 1;
    char tok[40];
    token(tok);
    FILE *f = fopen(argv[2], "w");
    if (!f) {
        perror(argv[2]);
        return 1;
    }
    int rc;
    if (strcmp(argv[1], "token") == 0) {
        fprintf(f, "/* generated by gen_model_description from the variable table and the state layout */\n"
                   "#include \"core_api.h\"\nconst char INST_TOKEN[] = \"%s\";\n", tok);
        rc = 0;
    } else {
        rc = strcmp(argv[1], "html") == 0   ? write_html(f, tok)
             : strcmp(argv[1], "fmi2") == 0 ? write_fmi2(f, tok, &sources)
                                            : write_fmi3(f, tok);
    }
    return fclose(f) == 0 ? rc : 1;
}
