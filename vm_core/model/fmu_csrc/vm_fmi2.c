/* FMI 2.0 co-simulation wrapper of the Virtual Muscle kernel (SPEC 8, "-o NAME.fmu").
 *
 * One instance = one muscle model (model_data.c) + its integrator state.
 * No global mutable data: any number of instances may live in one process.
 *
 * Variables (value references; the export writes the same table into
 * modelDescription.xml, vm_core/model/fmu.py):
 *   inputs   0 length (m), 1 activation (1, clipped to [0, 1]),
 *            2 frequency (pps, Intramuscular FES only)
 *   outputs  3 force (N), 4 activation_out (1), 5 force_f0 (F0),
 *            6 fascicle_length (L0), 7 fascicle_velocity (L0/s)
 *   calculatedParameter  8 mass (g), 9 L0 (cm), 10 L0T (cm), 11 Lpath (cm),
 *            12 F0 (N), 13 Lmax (L0)
 *
 * Inputs over a do-step (canInterpolateInputs): linear, with the derivatives
 * set by fmi2SetRealInputDerivatives (order 1) for that step; an input
 * without one is extrapolated linearly from the previous and the current
 * communication point's values (held on the first step).  The step is one
 * input interval of the kernel, internal steps <= 1 ms whatever its size.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vm_fmi2.h"
#include "vm_fmu_kernel.h"
#include "vm_fmu_model.h"

enum {
    VR_LENGTH, VR_ACTIVATION, VR_FREQUENCY,
    VR_FORCE, VR_ACTIVATION_OUT, VR_FORCE_F0, VR_FASCICLE_LENGTH, VR_FASCICLE_VELOCITY,
    VR_MASS, VR_L0, VR_L0T, VR_LPATH, VR_F0, VR_LMAX,
    VR_COUNT
};
#define N_INPUTS 3

/* SPEC 1.5 limits (the numbers of vm_core/model/inputs.py) */
#define MAX_STEP 10.0      /* s: a communication step is at most this (MAX_STEP_S) */
#define MIN_STEP 1e-12     /* s: ... and at least this, SPEC's "> 0" (MIN_STEP_S) */
#define MAX_RUN 1e5        /* s: a run is at most this long (MAX_SPAN_S) */
#define TIME_TOL 1e-9      /* s per s: currentCommunicationPoint vs the FMU's time */

#define STATE_MAGIC 0x564d4653u   /* "VMFS" */
#define FES 3

typedef enum { PH_INSTANTIATED, PH_INIT, PH_STEPPING, PH_TERMINATED } phase_t;

/* Everything a run continues from: saved whole by fmi2GetFMUstate. */
typedef struct {
    double time;               /* s */
    double cur[N_INPUTS];      /* inputs at the current time (raw, SI as set) */
    double prev[N_INPUTS];     /* inputs at the previous communication point */
    double der[N_INPUTS];      /* derivatives set for the next do-step */
    int has_der[N_INPUTS];
    int has_prev;              /* a previous communication point exists */
    double h_prev;             /* length of the previous do-step, s */
    double start_time;
    int initialised;           /* state[] holds a valid state */
    phase_t phase;
} io_t;

typedef struct {
    unsigned magic;
    const vm_fmu_model *md;
    size_t nstate;
    io_t io;
    /* double state[nstate] follows */
} saved_t;

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int logging;
    const vm_fmu_model *md;
    vm_fmu_kernel *k;          /* the model and its integrator state */
    double *backup;            /* nstate doubles: the state before a do-step */
    size_t nstate;
    io_t io;
} inst_t;

/* ---- memory and logging ---------------------------------------------------- */
static void *mem_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size) {
    if (cb->allocateMemory) return cb->allocateMemory(n, size);
    return calloc(n, size);
}

static void mem_free(const fmi2CallbackFunctions *cb, void *p) {
    if (!p) return;
    if (cb->freeMemory) cb->freeMemory(p);
    else free(p);
}

/* Send one message through the importer's logger.  The text goes as the
 * format argument (the standard's convention), with every '%' doubled. */
#if defined(__GNUC__)
__attribute__((format(printf, 5, 6)))
#endif
static void log_msg(const fmi2CallbackFunctions *cb, const char *name, fmi2Status st,
                    const char *category, const char *fmt, ...) {
    char text[512], esc[1024];
    va_list ap;
    size_t i, j = 0;
    if (!cb || !cb->logger) return;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    for (i = 0; text[i] && j + 2 < sizeof esc; i++) {
        if (text[i] == '%') esc[j++] = '%';
        esc[j++] = text[i];
    }
    esc[j] = 0;
    cb->logger(cb->componentEnvironment, name ? name : "", st, category, esc);
}

#define ERR(in, ...) (log_msg(&(in)->cb, (in)->name, fmi2Error, "logStatusError", __VA_ARGS__), \
                      fmi2Error)

static int has_var(const vm_fmu_model *md, fmi2ValueReference vr) {
    switch (vr) {
    case VR_FREQUENCY: return md->strategy == FES;
    case VR_ACTIVATION_OUT: return (md->outputs & VM_OUT_ACTIVATION) != 0;
    case VR_FORCE_F0: return (md->outputs & VM_OUT_FORCE_F0) != 0;
    case VR_FASCICLE_LENGTH: return (md->outputs & VM_OUT_FASCICLE_LENGTH) != 0;
    case VR_FASCICLE_VELOCITY: return (md->outputs & VM_OUT_FASCICLE_VELOCITY) != 0;
    default: return vr < VR_COUNT;
    }
}

static const char *input_name(int i) {
    return i == VR_LENGTH ? "length" : (i == VR_ACTIVATION ? "activation" : "frequency");
}

static double clip01(double u) { return u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u); }

/* SPEC 1.5: NULL when value is a valid input i, else the rule it breaks. */
static const char *input_rule(int i, double v) {
    if (!isfinite(v)) return "must be finite";
    if (i == VR_LENGTH && !(v > 0.0)) return "must be > 0 (m)";
    if (i == VR_FREQUENCY && !(v >= 0.0)) return "must be >= 0 (pps)";
    return NULL;
}

static void start_values(inst_t *in) {
    const vm_fmu_model *md = in->md;
    memset(&in->io, 0, sizeof in->io);
    in->io.cur[VR_LENGTH] = (md->L0 + md->L0T) / 100.0;   /* SPEC 8 start values */
    in->io.cur[VR_ACTIVATION] = 0.0;
    in->io.cur[VR_FREQUENCY] = 0.0;
    in->io.phase = PH_INSTANTIATED;
}

static void initialise(inst_t *in) {
    vm_fmu_initial_state(in->k, in->io.cur[VR_LENGTH] * 100.0);
    in->io.initialised = 1;
    in->io.has_prev = 0;
    in->io.time = in->io.start_time;
}

/* ---- common functions ------------------------------------------------------------ */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    (void)nCategories;
    (void)categories;
    in->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    const vm_fmu_model *md = &vm_fmu_model_data;
    fmi2CallbackFunctions cb;
    inst_t *in;
    const char *why = "";
    size_t nlen;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions) return NULL;
    cb = *functions;            /* the importer's struct may not outlive this call */
    if (!instanceName || !instanceName[0]) {
        log_msg(&cb, "", fmi2Error, "logStatusError", "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        log_msg(&cb, instanceName, fmi2Error, "logStatusError",
                "fmi2Instantiate: %s is a co-simulation FMU only (Model Exchange is not offered)",
                md->identifier);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, md->guid) != 0) {
        log_msg(&cb, instanceName, fmi2Error, "logStatusError",
                "fmi2Instantiate: GUID %s does not match this binary's model %s (guid %s)",
                fmuGUID ? fmuGUID : "(null)", md->identifier, md->guid);
        return NULL;
    }
    in = (inst_t *)mem_alloc(&cb, 1, sizeof *in);
    if (!in) return NULL;
    memset(in, 0, sizeof *in);
    in->cb = cb;
    in->md = md;
    in->logging = loggingOn ? 1 : 0;
    in->k = vm_fmu_kernel_new(md, &why);
    if (!in->k) {
        log_msg(&cb, instanceName, fmi2Error, "logStatusError",
                "fmi2Instantiate: the embedded model cannot run: %s", why);
        mem_free(&cb, in);
        return NULL;
    }
    nlen = strlen(instanceName) + 1;
    in->name = (char *)mem_alloc(&cb, nlen, 1);
    if (in->name) memcpy(in->name, instanceName, nlen);
    in->nstate = vm_fmu_state_len(in->k);
    in->backup = (double *)mem_alloc(&cb, in->nstate, sizeof(double));
    if (!in->name || !in->backup) {
        log_msg(&cb, instanceName, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
        mem_free(&cb, in->name);
        mem_free(&cb, in->backup);
        vm_fmu_kernel_free(in->k);
        mem_free(&cb, in);
        return NULL;
    }
    start_values(in);
    if (in->logging)
        log_msg(&cb, in->name, fmi2OK, "logAll", "instantiated %s (muscle %s, %d units)",
                md->identifier, md->name, md->n_units);
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    fmi2CallbackFunctions cb;
    if (!in) return;
    cb = in->cb;
    mem_free(&cb, in->backup);
    vm_fmu_kernel_free(in->k);
    mem_free(&cb, in->name);
    mem_free(&cb, in);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    (void)toleranceDefined;
    (void)tolerance;
    if (in->io.phase != PH_INSTANTIATED)
        return ERR(in, "fmi2SetupExperiment: only allowed after fmi2Instantiate or fmi2Reset");
    if (!isfinite(startTime))
        return ERR(in, "fmi2SetupExperiment: startTime %g is not finite", startTime);
    if (stopTimeDefined && !(isfinite(stopTime) && stopTime >= startTime))
        return ERR(in, "fmi2SetupExperiment: stopTime %g is not finite or before startTime %g",
                   stopTime, startTime);
    if (stopTimeDefined && stopTime - startTime > MAX_RUN)
        return ERR(in, "fmi2SetupExperiment: a run is at most %g s (stopTime - startTime = %g s)",
                   MAX_RUN, stopTime - startTime);
    in->io.start_time = startTime;
    in->io.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (in->io.phase != PH_INSTANTIATED)
        return ERR(in, "fmi2EnterInitializationMode: only allowed after fmi2Instantiate, "
                       "fmi2SetupExperiment or fmi2Reset");
    in->io.phase = PH_INIT;
    initialise(in);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (in->io.phase != PH_INIT)
        return ERR(in, "fmi2ExitInitializationMode: not in initialization mode");
    initialise(in);     /* at the equilibrium of the initial length (SPEC 4) */
    in->io.phase = PH_STEPPING;
    if (in->logging)
        log_msg(&in->cb, in->name, fmi2OK, "logAll",
                "initialised at length %.17g m: fascicle length %.17g L0, force %.17g N",
                in->io.cur[VR_LENGTH], vm_fmu_fascicle_length(in->k),
                vm_fmu_force(in->k, in->io.cur[VR_LENGTH] * 100.0) * in->md->F0);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (in->io.phase != PH_STEPPING)
        return ERR(in, "fmi2Terminate: only allowed after initialization");
    in->io.phase = PH_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    start_values(in);
    return fmi2OK;
}

/* ---- values -------------------------------------------------------------------- */
static double output_value(inst_t *in, fmi2ValueReference vr) {
    const vm_fmu_model *md = in->md;
    double lmt = in->io.cur[VR_LENGTH] * 100.0;
    switch (vr) {
    case VR_LENGTH: case VR_ACTIVATION: case VR_FREQUENCY: return in->io.cur[vr];
    case VR_FORCE: return vm_fmu_force(in->k, lmt) * md->F0;
    case VR_ACTIVATION_OUT: return clip01(in->io.cur[VR_ACTIVATION]);
    case VR_FORCE_F0: return vm_fmu_force(in->k, lmt);
    case VR_FASCICLE_LENGTH: return vm_fmu_fascicle_length(in->k);
    case VR_FASCICLE_VELOCITY: return vm_fmu_fascicle_velocity(in->k);
    case VR_MASS: return md->mass;
    case VR_L0: return md->L0;
    case VR_L0T: return md->L0T;
    case VR_LPATH: return md->Lpath;
    case VR_F0: return md->F0;
    case VR_LMAX: return md->Lmax;
    default: return 0.0;
    }
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    inst_t *in = (inst_t *)c;
    size_t i;
    if (!in) return fmi2Error;
    if (nvr && (!vr || !value)) return ERR(in, "fmi2GetReal: NULL argument");
    for (i = 0; i < nvr; i++) {
        if (!has_var(in->md, vr[i]))
            return ERR(in, "fmi2GetReal: no Real variable with value reference %u", vr[i]);
        if (vr[i] >= VR_FORCE && vr[i] <= VR_FASCICLE_VELOCITY && !in->io.initialised)
            initialise(in);
        value[i] = output_value(in, vr[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    inst_t *in = (inst_t *)c;
    size_t i;
    int relength = 0;
    if (!in) return fmi2Error;
    if (nvr && (!vr || !value)) return ERR(in, "fmi2SetReal: NULL argument");
    if (in->io.phase == PH_TERMINATED)
        return ERR(in, "fmi2SetReal: the instance is terminated (call fmi2Reset)");
    for (i = 0; i < nvr; i++) {          /* check all before setting any */
        const char *rule;
        if (!has_var(in->md, vr[i]))
            return ERR(in, "fmi2SetReal: no Real variable with value reference %u", vr[i]);
        if (vr[i] >= N_INPUTS)
            return ERR(in, "fmi2SetReal: value reference %u is not an input (only length, "
                           "activation%s can be set)", vr[i],
                       in->md->strategy == FES ? ", frequency" : "");
        rule = input_rule((int)vr[i], value[i]);
        if (rule)
            return ERR(in, "fmi2SetReal: %s = %g at t = %g s %s; the value is refused",
                       input_name((int)vr[i]), value[i], in->io.time, rule);
    }
    for (i = 0; i < nvr; i++) {
        in->io.cur[vr[i]] = value[i];
        if (vr[i] == VR_LENGTH) relength = 1;
    }
    /* before stepping, the state follows the initial length */
    if (relength && in->io.phase == PH_INIT) initialise(in);
    else if (relength && in->io.phase == PH_INSTANTIATED) in->io.initialised = 0;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2GetInteger: the FMU has no Integer variables") : fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2GetBoolean: the FMU has no Boolean variables") : fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2GetString: the FMU has no String variables") : fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2SetInteger: the FMU has no Integer variables") : fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2SetBoolean: the FMU has no Boolean variables") : fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2SetString: the FMU has no String variables") : fmi2OK;
}

/* ---- FMU state ------------------------------------------------------------------- */
static size_t saved_bytes(size_t nstate) { return sizeof(saved_t) + nstate * sizeof(double); }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    inst_t *in = (inst_t *)c;
    saved_t *s;
    if (!in) return fmi2Error;
    if (!FMUstate) return ERR(in, "fmi2GetFMUstate: NULL argument");
    s = (saved_t *)*FMUstate;
    if (s && (s->magic != STATE_MAGIC || s->md != in->md || s->nstate != in->nstate))
        return ERR(in, "fmi2GetFMUstate: *FMUstate is not a state of this FMU");
    if (!s) {
        s = (saved_t *)mem_alloc(&in->cb, 1, saved_bytes(in->nstate));
        if (!s) return ERR(in, "fmi2GetFMUstate: out of memory");
    }
    s->magic = STATE_MAGIC;
    s->md = in->md;
    s->nstate = in->nstate;
    s->io = in->io;
    vm_fmu_save(in->k, (double *)(s + 1));
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    inst_t *in = (inst_t *)c;
    const saved_t *s = (const saved_t *)FMUstate;
    if (!in) return fmi2Error;
    if (!s || s->magic != STATE_MAGIC || s->md != in->md || s->nstate != in->nstate)
        return ERR(in, "fmi2SetFMUstate: not a state of this FMU (%s)", in->md->identifier);
    in->io = s->io;
    vm_fmu_restore(in->k, (const double *)(s + 1));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (!FMUstate) return fmi2OK;
    if (*FMUstate) {
        saved_t *s = (saved_t *)*FMUstate;
        s->magic = 0;
        mem_free(&in->cb, s);
    }
    *FMUstate = NULL;
    return fmi2OK;
}

/* Serialized layout, all doubles: a header (magic, format 1, nstate, a hash
 * of the guid, so that another model's state is refused), the io fields,
 * then the integrator state. */
#define SER_HEAD 4
#define SER_IO (1 + 3 * N_INPUTS + N_INPUTS + 1 + 1 + 1 + 1 + 1)
static size_t ser_size(size_t nstate) { return (SER_HEAD + SER_IO + nstate) * sizeof(double); }

static double model_tag(const vm_fmu_model *md) {
    /* a number that differs between models: the FNV-1a hash of the guid */
    unsigned long h = 2166136261ul;
    const char *p;
    for (p = md->guid; *p; p++) h = ((h ^ (unsigned char)*p) * 16777619ul) & 0xfffffffful;
    return (double)h;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    inst_t *in = (inst_t *)c;
    const saved_t *s = (const saved_t *)FMUstate;
    if (!in) return fmi2Error;
    if (!s || !size || s->magic != STATE_MAGIC || s->md != in->md)
        return ERR(in, "fmi2SerializedFMUstateSize: not a state of this FMU");
    *size = ser_size(s->nstate);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    inst_t *in = (inst_t *)c;
    const saved_t *s = (const saved_t *)FMUstate;
    double *d;
    int i, j = 0;
    if (!in) return fmi2Error;
    if (!s || !serializedState || s->magic != STATE_MAGIC || s->md != in->md)
        return ERR(in, "fmi2SerializeFMUstate: not a state of this FMU");
    if (size < ser_size(s->nstate))
        return ERR(in, "fmi2SerializeFMUstate: buffer of %lu bytes, %lu needed",
                   (unsigned long)size, (unsigned long)ser_size(s->nstate));
    d = (double *)malloc(ser_size(s->nstate));
    if (!d) return ERR(in, "fmi2SerializeFMUstate: out of memory");
    d[j++] = (double)STATE_MAGIC;
    d[j++] = 1.0;
    d[j++] = (double)s->nstate;
    d[j++] = model_tag(in->md);
    d[j++] = s->io.time;
    for (i = 0; i < N_INPUTS; i++) d[j++] = s->io.cur[i];
    for (i = 0; i < N_INPUTS; i++) d[j++] = s->io.prev[i];
    for (i = 0; i < N_INPUTS; i++) d[j++] = s->io.der[i];
    for (i = 0; i < N_INPUTS; i++) d[j++] = (double)s->io.has_der[i];
    d[j++] = (double)s->io.has_prev;
    d[j++] = s->io.h_prev;
    d[j++] = s->io.start_time;
    d[j++] = (double)s->io.initialised;
    d[j++] = (double)s->io.phase;
    memcpy(d + j, (const double *)(s + 1), s->nstate * sizeof(double));
    memcpy(serializedState, d, ser_size(s->nstate));
    free(d);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    inst_t *in = (inst_t *)c;
    double *d;
    saved_t *s;
    int i, j = SER_HEAD;
    if (!in) return fmi2Error;
    if (!serializedState || !FMUstate) return ERR(in, "fmi2DeSerializeFMUstate: NULL argument");
    if (size != ser_size(in->nstate))
        return ERR(in, "fmi2DeSerializeFMUstate: %lu bytes is not a state of this FMU (%lu)",
                   (unsigned long)size, (unsigned long)ser_size(in->nstate));
    d = (double *)malloc(size);
    if (!d) return ERR(in, "fmi2DeSerializeFMUstate: out of memory");
    memcpy(d, serializedState, size);
    if (d[0] != (double)STATE_MAGIC || d[1] != 1.0 || d[2] != (double)in->nstate ||
        d[3] != model_tag(in->md)) {
        free(d);
        return ERR(in, "fmi2DeSerializeFMUstate: not a state of this FMU (%s)", in->md->identifier);
    }
    s = (saved_t *)*FMUstate;
    if (s && (s->magic != STATE_MAGIC || s->md != in->md)) s = NULL;
    if (!s) s = (saved_t *)mem_alloc(&in->cb, 1, saved_bytes(in->nstate));
    if (!s) {
        free(d);
        return ERR(in, "fmi2DeSerializeFMUstate: out of memory");
    }
    s->magic = STATE_MAGIC;
    s->md = in->md;
    s->nstate = in->nstate;
    s->io.time = d[j++];
    for (i = 0; i < N_INPUTS; i++) s->io.cur[i] = d[j++];
    for (i = 0; i < N_INPUTS; i++) s->io.prev[i] = d[j++];
    for (i = 0; i < N_INPUTS; i++) s->io.der[i] = d[j++];
    for (i = 0; i < N_INPUTS; i++) s->io.has_der[i] = d[j++] != 0.0;
    s->io.has_prev = d[j++] != 0.0;
    s->io.h_prev = d[j++];
    s->io.start_time = d[j++];
    s->io.initialised = d[j++] != 0.0;
    s->io.phase = (phase_t)(int)d[j++];
    memcpy((double *)(s + 1), d + j, in->nstate * sizeof(double));
    free(d);
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    inst_t *in = (inst_t *)c;
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    if (!in) return fmi2Error;
    return ERR(in, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative "
                   "is false)");
}

/* ---- co-simulation ------------------------------------------------------------------ */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    inst_t *in = (inst_t *)c;
    size_t i;
    if (!in) return fmi2Error;
    if (nvr && (!vr || !order || !value))
        return ERR(in, "fmi2SetRealInputDerivatives: NULL argument");
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= N_INPUTS || !has_var(in->md, vr[i]))
            return ERR(in, "fmi2SetRealInputDerivatives: value reference %u is not an input",
                       vr[i]);
        if (order[i] != 1)
            return ERR(in, "fmi2SetRealInputDerivatives: order %d of %s (only order 1: "
                           "maxInputDerivativeOrder is 1)", order[i], input_name((int)vr[i]));
        if (!isfinite(value[i]))
            return ERR(in, "fmi2SetRealInputDerivatives: the derivative of %s (%g) is not finite",
                       input_name((int)vr[i]), value[i]);
    }
    for (i = 0; i < nvr; i++) {
        in->io.der[vr[i]] = value[i];
        in->io.has_der[vr[i]] = 1;
    }
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    inst_t *in = (inst_t *)c;
    (void)vr;
    (void)order;
    (void)value;
    if (!in) return fmi2Error;
    return nvr ? ERR(in, "fmi2GetRealOutputDerivatives: not provided "
                         "(maxOutputDerivativeOrder is 0)") : fmi2OK;
}

/* The value of input i at the end of a step of h seconds (see the top). */
static double input_end(const io_t *io, int i, double h) {
    if (io->has_der[i]) return io->cur[i] + io->der[i] * h;
    if (io->has_prev && io->h_prev > 0.0)
        return io->cur[i] + (io->cur[i] - io->prev[i]) / io->h_prev * h;
    return io->cur[i];
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    inst_t *in = (inst_t *)c;
    io_t *io;
    double h = communicationStepSize, t = currentCommunicationPoint, end[N_INPUTS];
    double L, V, F;
    int i;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in) return fmi2Error;
    io = &in->io;
    if (io->phase != PH_STEPPING)
        return ERR(in, "fmi2DoStep: not allowed %s", io->phase == PH_TERMINATED ?
                   "after fmi2Terminate" : "before fmi2ExitInitializationMode");
    /* SPEC 1.5: a step is finite, > 0 and at most 10 s */
    if (!isfinite(h) || !(h > 0.0))
        return ERR(in, "fmi2DoStep: communication step %g s at t = %g s must be finite and > 0",
                   h, t);
    if (h < MIN_STEP)
        return ERR(in, "fmi2DoStep: communication step %g s at t = %g s is below the floor of %g s",
                   h, t, MIN_STEP);
    if (h > MAX_STEP)
        return ERR(in, "fmi2DoStep: communication step %g s at t = %g s is over the limit of %g s",
                   h, t, MAX_STEP);
    if (!isfinite(t) || fabs(t - io->time) > TIME_TOL * (1.0 + fabs(io->time)))
        return ERR(in, "fmi2DoStep: currentCommunicationPoint %.17g s is not the FMU's time "
                       "%.17g s", t, io->time);
    if (t + h - io->start_time > MAX_RUN)
        return ERR(in, "fmi2DoStep: a run is at most %g s (t + h = %g s from start %g s)",
                   MAX_RUN, t + h, io->start_time);
    for (i = 0; i < N_INPUTS; i++) end[i] = input_end(io, i, h);
    if (!(end[VR_LENGTH] > 0.0) || !isfinite(end[VR_LENGTH]))
        return ERR(in, "fmi2DoStep: length %g m at t = %g s (%s to the end of the step) must be "
                       "> 0", end[VR_LENGTH], t + h,
                   io->has_der[VR_LENGTH] ? "moved by its derivative" : "extrapolated");
    if (end[VR_FREQUENCY] < 0.0) end[VR_FREQUENCY] = 0.0;
    if (!isfinite(end[VR_ACTIVATION]) || !isfinite(end[VR_FREQUENCY]))
        return ERR(in, "fmi2DoStep: an input is not finite at the end of the step (t = %g s)",
                   t + h);
    vm_fmu_save(in->k, in->backup);
    vm_fmu_advance(in->k, h, io->cur[VR_LENGTH] * 100.0, end[VR_LENGTH] * 100.0,
                   clip01(io->cur[VR_ACTIVATION]), clip01(end[VR_ACTIVATION]),
                   io->cur[VR_FREQUENCY], end[VR_FREQUENCY]);
    L = vm_fmu_fascicle_length(in->k);
    V = vm_fmu_fascicle_velocity(in->k);
    F = vm_fmu_force(in->k, end[VR_LENGTH] * 100.0);
    if (!isfinite(L) || !isfinite(V) || !isfinite(F)) {
        vm_fmu_restore(in->k, in->backup);
        return ERR(in, "fmi2DoStep: the model left the finite range between t = %g and %g s; "
                       "the state before the step is kept", t, t + h);
    }
    for (i = 0; i < N_INPUTS; i++) {
        io->prev[i] = io->cur[i];
        io->cur[i] = end[i];
        io->has_der[i] = 0;
    }
    io->has_prev = 1;
    io->h_prev = h;
    io->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    return ERR(in, "fmi2CancelStep: fmi2DoStep never runs asynchronously");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (!value) return ERR(in, "fmi2GetStatus: NULL argument");
    if (s == fmi2DoStepStatus) {
        *value = fmi2OK;     /* every do-step completes before it returns */
        return fmi2OK;
    }
    return ERR(in, "fmi2GetStatus: status kind %d is not provided", (int)s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (!value) return ERR(in, "fmi2GetRealStatus: NULL argument");
    if (s == fmi2LastSuccessfulTime) {
        *value = in->io.time;
        return fmi2OK;
    }
    return ERR(in, "fmi2GetRealStatus: status kind %d is not provided", (int)s);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    inst_t *in = (inst_t *)c;
    (void)value;
    if (!in) return fmi2Error;
    return ERR(in, "fmi2GetIntegerStatus: status kind %d is not provided", (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    inst_t *in = (inst_t *)c;
    if (!in) return fmi2Error;
    if (!value) return ERR(in, "fmi2GetBooleanStatus: NULL argument");
    if (s == fmi2Terminated) {
        *value = fmi2False;  /* the FMU never asks to end a simulation */
        return fmi2OK;
    }
    return ERR(in, "fmi2GetBooleanStatus: status kind %d is not provided", (int)s);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    inst_t *in = (inst_t *)c;
    (void)value;
    if (!in) return fmi2Error;
    return ERR(in, "fmi2GetStringStatus: status kind %d is not provided", (int)s);
}
