/* Writes modelDescription.xml from the variable table (model_variables.h),
 * so that the value references, units and dependencies the binary uses and
 * the ones the XML declares cannot drift apart.
 * Usage: gen_model_description OUTPUT.xml */
#include <stdio.h>
#include <string.h>

#include "model_variables.h"

#ifndef DEA_GUID
#error "DEA_GUID must be defined by the build"
#endif
#ifndef DEA_VERSION
#define DEA_VERSION "0.0.0"
#endif

typedef struct {
    const char *name;
    int kg, m, s, A, rad;
} UnitInfo;

#define UNIT_INFO(name, kg, m, s, A, rad) {name, kg, m, s, A, rad},
static const UnitInfo UNITS[] = {DEA_UNITS(UNIT_INFO)};
#define N_UNITS (sizeof UNITS / sizeof UNITS[0])

/* The full table rows, as text for the XML. */
typedef struct {
    const char *causality, *variability, *type;
} VarText;
#define VAR_TEXT(vr, name, type, caus, variab, init, field, unit, start, range, dep, desc) \
    {#caus, #variab, #type},
static const VarText VAR_TEXTS[] = {DEA_VARIABLES(VAR_TEXT)};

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

static void lower(const char *in, char *out, size_t n)
{
    size_t i = 0;
    for (; in[i] && i + 1 < n; ++i) out[i] = (char)(in[i] >= 'A' && in[i] <= 'Z' ? in[i] + 32 : in[i]);
    out[i] = '\0';
}

/* 1-based index of the variable with value reference vr. */
static size_t index_of(unsigned vr)
{
    for (size_t i = 0; i < DEA_NVARS; ++i)
        if (DEA_VAR_TABLE[i].vr == vr) return i + 1;
    return 0;
}

/* Declared type name for a unit: "Type_" followed by the unit with '/' and
 * '.' spelt out, so that every Real refers to a SimpleType. */
static void type_for_unit(const char *unit, char *out, size_t n)
{
    size_t k = (size_t)snprintf(out, n, "Type_");
    for (const char *p = unit; *p && k + 5 < n; ++p) {
        if (*p == '/') k += (size_t)snprintf(out + k, n - k, "_per_");
        else if (*p == '.') out[k++] = '_';
        else out[k++] = *p;
    }
    out[k] = '\0';
    if (strcmp(unit, "1") == 0) snprintf(out, n, "Type_dimensionless");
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

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s OUTPUT.xml\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "w");
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    for (size_t i = 1; i < DEA_NVARS; ++i)
        if (DEA_VAR_TABLE[i].vr <= DEA_VAR_TABLE[i - 1].vr) {
            fprintf(stderr, "model_variables.h: value references must increase (%s)\n",
                    DEA_VAR_TABLE[i].name);
            return 1;
        }

    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f,
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"ConstantForceDEA\" guid=\"%s\"\n"
            "  description=\"Constant-force dielectric elastomer actuator: pure-shear VHB film (RC "
            "circuit, Maxwell force, QLV Ogden/Prony film) in parallel with a compliant double "
            "slider-crank frame\"\n"
            "  version=\"%s\" generationTool=\"deasim gen_model_description\"\n"
            "  variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
            DEA_GUID, DEA_VERSION);
    fprintf(f, "  <CoSimulation modelIdentifier=\"ConstantForceDEA\" needsExecutionTool=\"false\"\n"
               "    canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\"\n"
               "    maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\"\n"
               "    canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\"\n"
               "    canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"\n"
               "    providesDirectionalDerivative=\"false\"/>\n");

    fprintf(f, "  <UnitDefinitions>\n");
    for (size_t u = 0; u < N_UNITS; ++u) {
        fprintf(f, "    <Unit name=\"%s\">\n", UNITS[u].name);
        put_base_unit(f, &UNITS[u]);
        fprintf(f, "    </Unit>\n");
    }
    fprintf(f, "  </UnitDefinitions>\n");

    fprintf(f, "  <TypeDefinitions>\n");
    for (size_t u = 0; u < N_UNITS; ++u) {
        char tname[64];
        type_for_unit(UNITS[u].name, tname, sizeof tname);
        fprintf(f, "    <SimpleType name=\"%s\">\n      <Real unit=\"%s\"/>\n    </SimpleType>\n", tname,
                UNITS[u].name);
    }
    fprintf(f, "  </TypeDefinitions>\n");

    fprintf(f, "  <LogCategories>\n"
               "    <Category name=\"logEvents\" description=\"Solver restarts and other events\"/>\n"
               "    <Category name=\"logStatusWarning\" description=\"Breakdown field, lost film tension, "
               "inputs outside the domain\"/>\n"
               "    <Category name=\"logStatusDiscard\" description=\"Steps refused or failed "
               "(the FMU stays at the step's start)\"/>\n"
               "    <Category name=\"logStatusError\" description=\"Refused calls and parameters\"/>\n"
               "    <Category name=\"logAll\" description=\"Everything\"/>\n"
               "  </LogCategories>\n");
    fprintf(f, "  <DefaultExperiment startTime=\"%g\" stopTime=\"%g\" tolerance=\"%g\" stepSize=\"%g\"/>\n",
            DEA_DEFAULT_START, DEA_DEFAULT_STOP, DEA_DEFAULT_TOLERANCE, DEA_DEFAULT_STEP);

    fprintf(f, "  <ModelVariables>\n");
    for (size_t i = 0; i < DEA_NVARS; ++i) {
        const VarInfo *v = &DEA_VAR_TABLE[i];
        char caus[16], variab[16];
        lower(VAR_TEXTS[i].causality, caus, sizeof caus);
        lower(VAR_TEXTS[i].variability, variab, sizeof variab);
        fprintf(f, "    <!-- index %zu -->\n    <ScalarVariable name=\"%s\" valueReference=\"%u\" "
                   "causality=\"%s\" variability=\"%s\"\n      description=\"",
                i + 1, v->name, v->vr, caus, variab);
        put_escaped(f, v->description);
        fputs("\">\n", f);
        const int has_start = v->causality != VC_OUTPUT;
        if (v->type == VT_REAL) {
            char tname[64];
            type_for_unit(v->unit, tname, sizeof tname);
            fprintf(f, "      <Real declaredType=\"%s\" unit=\"%s\"", tname, v->unit);
            if (has_start) fprintf(f, " start=\"%.17g\"", v->start);
            fputs("/>\n", f);
        } else if (v->type == VT_INTEGER) {
            if (has_start) fprintf(f, "      <Integer start=\"%d\"/>\n", (int)v->start);
            else fputs("      <Integer/>\n", f);
        } else {
            fprintf(f, "      <Boolean start=\"%s\"/>\n", v->start != 0.0 ? "true" : "false");
        }
        fputs("    </ScalarVariable>\n", f);
    }
    fprintf(f, "  </ModelVariables>\n");

    const unsigned dep_bits[4] = {DEP_V_B, DEP_X, DEP_V, DEP_A};
    const size_t dep_index[4] = {index_of(VR_V_B), index_of(VR_X), index_of(VR_V), index_of(VR_A)};
    fprintf(f, "  <ModelStructure>\n    <Outputs>\n");
    for (size_t i = 0; i < DEA_NVARS; ++i) {
        const VarInfo *v = &DEA_VAR_TABLE[i];
        if (v->causality != VC_OUTPUT) continue;
        fprintf(f, "      <Unknown index=\"%zu\" dependencies=\"", i + 1);
        int first = 1;
        for (int k = 0; k < 4; ++k)
            if (v->dep & dep_bits[k]) {
                fprintf(f, first ? "%zu" : " %zu", dep_index[k]);
                first = 0;
            }
        fputs("\"/>\n", f);
    }
    /* at initialisation an output depends on the inputs and on parameters:
     * no dependencies attribute means "on all knowns" */
    fprintf(f, "    </Outputs>\n    <InitialUnknowns>\n");
    for (size_t i = 0; i < DEA_NVARS; ++i)
        if (DEA_VAR_TABLE[i].causality == VC_OUTPUT) fprintf(f, "      <Unknown index=\"%zu\"/>\n", i + 1);
    fprintf(f, "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    return fclose(f) == 0 ? 0 : 1;
}
