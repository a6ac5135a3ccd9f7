/* CPython binding of the C kernel (vm_core/model/csrc). Thin: it checks every
 * array's dtype and length, every index and every state against the model,
 * raising ValueError naming the argument, then calls C. Value rules (which
 * parameters and inputs are valid) live in vm_core. No numpy C API: arrays
 * travel through the buffer protocol (outputs are caller-allocated). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>
#include "csrc/vm_kernel.h"

/* ---- buffers ---- */
static const char *fmt_char(const Py_buffer *b)
{
    const char *f = b->format ? b->format : "B";
    if (*f == '<' || *f == '=' || *f == '@' || *f == '!' || *f == '>') f++;
    return f;
}

/* a C-contiguous float64 buffer of n items (n < 0: any length) */
static int get_f64(PyObject *o, const char *name, Py_ssize_t n, int writable, Py_buffer *b)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, b, flags) != 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: expected a contiguous%s float64 array, got %.80s",
                     name, writable ? " writable" : "", Py_TYPE(o)->tp_name);
        return -1;
    }
    if (b->itemsize != 8 || strcmp(fmt_char(b), "d") != 0) {
        PyErr_Format(PyExc_ValueError, "%s: expected dtype float64, got format '%s'", name,
                     b->format ? b->format : "B");
        PyBuffer_Release(b);
        return -1;
    }
    if (n >= 0 && b->len / 8 != n) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd values, got %zd", name, n,
                     (Py_ssize_t)(b->len / 8));
        PyBuffer_Release(b);
        return -1;
    }
    return 0;
}

static int get_i64(PyObject *o, const char *name, Py_ssize_t n, Py_buffer *b)
{
    const char *f;
    if (PyObject_GetBuffer(o, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: expected a contiguous int64 array, got %.80s",
                     name, Py_TYPE(o)->tp_name);
        return -1;
    }
    f = fmt_char(b);
    if (b->itemsize != 8 || !(strcmp(f, "q") == 0 || strcmp(f, "l") == 0)) {
        PyErr_Format(PyExc_ValueError, "%s: expected dtype int64, got format '%s'", name,
                     b->format ? b->format : "B");
        PyBuffer_Release(b);
        return -1;
    }
    if (n >= 0 && b->len / 8 != n) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd values, got %zd", name, n,
                     (Py_ssize_t)(b->len / 8));
        PyBuffer_Release(b);
        return -1;
    }
    return 0;
}

static int check_finite(const Py_buffer *b, const char *name)
{
    const double *x = (const double *)b->buf;
    Py_ssize_t k, n = b->len / 8;
    for (k = 0; k < n; k++) {
        if (!isfinite(x[k])) {
            PyErr_Format(PyExc_ValueError, "%s: value %zd is not finite (%s)", name, k,
                         isnan(x[k]) ? "nan" : (x[k] > 0 ? "inf" : "-inf"));
            return -1;
        }
    }
    return 0;
}

/* ======================================================================
 * KernelModel: a vm_model
 * ====================================================================== */
typedef struct {
    PyObject_HEAD
    vm_model *m;
} KModel;

static void KModel_dealloc(KModel *self)
{
    vm_model_free(self->m);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int KModel_init(KModel *self, PyObject *args, PyObject *kw)
{
    static char *kwl[] = {"G", "TP", "UT", "UP", "UTHR", NULL};
    PyObject *oG, *oTP, *oUT, *oUP, *oUTHR;
    Py_buffer bG, bTP, bUT, bUP, bUTHR;
    Py_ssize_t nt, nu, j;
    int err = 0, bad = -1, rc = -1;
    const int64_t *ut;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOOOO", kwl, &oG, &oTP, &oUT, &oUP, &oUTHR))
        return -1;
    if (self->m) { vm_model_free(self->m); self->m = NULL; }
    if (get_f64(oG, "G", VM_NG, 0, &bG)) return -1;
    if (get_f64(oTP, "TP", -1, 0, &bTP)) { PyBuffer_Release(&bG); return -1; }
    if (get_i64(oUT, "UT", -1, &bUT)) { PyBuffer_Release(&bG); PyBuffer_Release(&bTP); return -1; }
    nu = bUT.len / 8;
    if (get_f64(oUP, "UP", -1, 0, &bUP)) goto rel3;
    if (get_f64(oUTHR, "UTHR", -1, 0, &bUTHR)) goto rel4;
    nt = bTP.len / 8 / VM_NTP;
    if (bTP.ndim != 2 || bTP.shape[1] != VM_NTP || nt < 1 || nt > 100000) {
        PyErr_Format(PyExc_ValueError,
                     "TP: expected a (fiber types, %d) array with at least one row", VM_NTP);
        goto rel5;
    }
    if (bUP.len / 8 != nu) {
        PyErr_Format(PyExc_ValueError, "UP: %zd unit PCSA values for %zd units (UT)",
                     (Py_ssize_t)(bUP.len / 8), nu);
        goto rel5;
    }
    if (bUTHR.len / 8 != nu) {
        PyErr_Format(PyExc_ValueError, "UTHR: %zd unit thresholds for %zd units (UT)",
                     (Py_ssize_t)(bUTHR.len / 8), nu);
        goto rel5;
    }
    if (nu > 10000000) {
        PyErr_Format(PyExc_ValueError, "UT: %zd units is too many", nu);
        goto rel5;
    }
    ut = (const int64_t *)bUT.buf;
    for (j = 0; j < nu; j++) {
        if (ut[j] < 0 || ut[j] >= nt) {
            PyErr_Format(PyExc_ValueError,
                         "UT: unit %zd has fiber-type index %lld, outside 0..%zd", j,
                         (long long)ut[j], nt - 1);
            goto rel5;
        }
    }
    if (check_finite(&bG, "G") || check_finite(&bTP, "TP") || check_finite(&bUP, "UP")
        || check_finite(&bUTHR, "UTHR"))
        goto rel5;
    {
        double s = ((const double *)bG.buf)[VM_G_STRAT];
        if (!(s == 0.0 || s == 1.0 || s == 2.0 || s == 3.0)) {
            PyErr_Format(PyExc_ValueError, "G: strategy index G[%d] must be 0..3", VM_G_STRAT);
            goto rel5;
        }
    }
    self->m = vm_model_new((int)nt, (int)nu, (const double *)bG.buf, (const double *)bTP.buf,
                           ut, (const double *)bUP.buf, (const double *)bUTHR.buf, &err, &bad);
    if (!self->m) {
        if (err == VM_ERR_NOMEM) PyErr_NoMemory();
        else PyErr_Format(PyExc_ValueError, "the kernel refused the model (code %d)", err);
        goto rel5;
    }
    rc = 0;
rel5:
    PyBuffer_Release(&bUTHR);
rel4:
    PyBuffer_Release(&bUP);
rel3:
    PyBuffer_Release(&bUT);
    PyBuffer_Release(&bTP);
    PyBuffer_Release(&bG);
    return rc;
}

static int km_ready(KModel *self)
{
    if (!self->m) {
        PyErr_SetString(PyExc_ValueError, "model: not initialised");
        return 0;
    }
    return 1;
}

static PyObject *KModel_tendon(KModel *self, PyObject *const *a, Py_ssize_t n)
{
    double lmt, L;
    if (!km_ready(self)) return NULL;
    if (n != 2) { PyErr_SetString(PyExc_TypeError, "tendon(lmt_cm, L)"); return NULL; }
    lmt = PyFloat_AsDouble(a[0]);
    L = PyFloat_AsDouble(a[1]);
    if (PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(vm_tendon_force(self->m, lmt, L));
}

static PyObject *KModel_passive_equilibrium(KModel *self, PyObject *arg)
{
    double lmt = PyFloat_AsDouble(arg);
    if (!km_ready(self) || PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(vm_passive_equilibrium(self->m, lmt));
}

static PyObject *KModel_closed_form_L(KModel *self, PyObject *arg)
{
    double lmt = PyFloat_AsDouble(arg);
    if (!km_ready(self) || PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(vm_closed_form_L(self->m, lmt));
}

static PyObject *KModel_init_state(KModel *self, PyObject *args)
{
    double lmt;
    int exact;
    PyObject *oy;
    Py_buffer by;
    if (!km_ready(self)) return NULL;
    if (!PyArg_ParseTuple(args, "dpO", &lmt, &exact, &oy)) return NULL;
    if (get_f64(oy, "y", vm_state_size(self->m), 1, &by)) return NULL;
    vm_init_state(self->m, lmt, exact, (double *)by.buf);
    PyBuffer_Release(&by);
    Py_RETURN_NONE;
}

/* linear interpolation of the input rows at t (the reference mode's inputs) */
static void interp_inputs(double t, Py_ssize_t n, const double *tg, const double *lg,
                          const double *ug, const double *fg, double *l, double *u,
                          double *f)
{
    Py_ssize_t lo = 0, hi = n - 1;
    double w;
    if (t <= tg[0]) { *l = lg[0]; *u = ug[0]; *f = fg[0]; return; }
    if (t >= tg[n - 1]) { *l = lg[n - 1]; *u = ug[n - 1]; *f = fg[n - 1]; return; }
    while (hi - lo > 1) {       /* tg[lo] < t < tg[hi] */
        Py_ssize_t mid = (lo + hi) / 2;
        if (tg[mid] < t) lo = mid;
        else hi = mid;
    }
    w = (t - tg[lo]) / (tg[lo + 1] - tg[lo]);
    *l = lg[lo] + w * (lg[lo + 1] - lg[lo]);
    *u = ug[lo] + w * (ug[lo + 1] - ug[lo]);
    *f = fg[lo] + w * (fg[lo + 1] - fg[lo]);
}

/* rhs(t, y, tg, lg, ug, fg, dy, J or None): dy = f(t, y) with the inputs
 * interpolated linearly in the rows (activation clipped to [0, 1]); J (n*n,
 * row-major) the analytic Jacobian if given. Returns Fse (F0). */
static PyObject *KModel_rhs(KModel *self, PyObject *const *a, Py_ssize_t na)
{
    static const char *names[] = {"tg", "lg", "ug", "fg"};
    Py_buffer by, bg[4], bdy, bJ;
    Py_ssize_t ny, ng = -1;
    double t, l, u, f, fse;
    int k, got = 0, haveJ;
    PyObject *res = NULL;
    if (!km_ready(self)) return NULL;
    if (na != 8) {
        PyErr_SetString(PyExc_TypeError, "rhs(t, y, tg, lg, ug, fg, dy, J)");
        return NULL;
    }
    t = PyFloat_AsDouble(a[0]);
    if (PyErr_Occurred()) return NULL;
    ny = vm_state_size(self->m);
    if (get_f64(a[1], "y", ny, 0, &by)) return NULL;
    for (k = 0; k < 4; k++) {
        if (get_f64(a[2 + k], names[k], ng, 0, &bg[k])) goto done;
        got++;
        if (k == 0) ng = bg[0].len / 8;
    }
    if (ng < 1) { PyErr_SetString(PyExc_ValueError, "tg: at least one row is needed"); goto done; }
    if (get_f64(a[6], "dy", ny, 1, &bdy)) goto done;
    haveJ = a[7] != Py_None;
    if (haveJ && get_f64(a[7], "J", ny * ny, 1, &bJ)) { PyBuffer_Release(&bdy); goto done; }
    interp_inputs(t, ng, (double *)bg[0].buf, (double *)bg[1].buf, (double *)bg[2].buf,
                  (double *)bg[3].buf, &l, &u, &f);
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    fse = vm_rhs(self->m, l, u, f, (const double *)by.buf, (double *)bdy.buf,
                 haveJ ? (double *)bJ.buf : NULL);
    if (haveJ) PyBuffer_Release(&bJ);
    PyBuffer_Release(&bdy);
    res = PyFloat_FromDouble(fse);
done:
    for (k = 0; k < got; k++) PyBuffer_Release(&bg[k]);
    PyBuffer_Release(&by);
    return res;
}

static PyObject *KModel_get_nt(KModel *self, void *c) { (void)c; if (!km_ready(self)) return NULL; return PyLong_FromLong(vm_model_nt(self->m)); }
static PyObject *KModel_get_nu(KModel *self, void *c) { (void)c; if (!km_ready(self)) return NULL; return PyLong_FromLong(vm_model_nu(self->m)); }
static PyObject *KModel_get_ns(KModel *self, void *c) { (void)c; if (!km_ready(self)) return NULL; return PyLong_FromLong(vm_state_size(self->m)); }
static PyObject *KModel_get_nc(KModel *self, void *c) { (void)c; if (!km_ready(self)) return NULL; return PyLong_FromLong(vm_cache_size(self->m)); }

static PyMethodDef KModel_methods[] = {
    {"tendon", (PyCFunction)(void (*)(void))KModel_tendon, METH_FASTCALL,
     "tendon(lmt_cm, L) -> Fse (F0)"},
    {"passive_equilibrium", (PyCFunction)KModel_passive_equilibrium, METH_O,
     "passive_equilibrium(lmt_cm) -> L (L0)"},
    {"closed_form_L", (PyCFunction)KModel_closed_form_L, METH_O,
     "closed_form_L(lmt_cm) -> L (L0)"},
    {"init_state", (PyCFunction)KModel_init_state, METH_VARARGS,
     "init_state(lmt_cm, exact, y_out)"},
    {"rhs", (PyCFunction)(void (*)(void))KModel_rhs, METH_FASTCALL,
     "rhs(t, y, tg, lg, ug, fg, dy_out, J_out or None) -> Fse"},
    {NULL, NULL, 0, NULL}
};

static PyGetSetDef KModel_getset[] = {
    {"n_types", (getter)KModel_get_nt, NULL, "fiber types", NULL},
    {"n_units", (getter)KModel_get_nu, NULL, "units", NULL},
    {"state_size", (getter)KModel_get_ns, NULL, "length of y", NULL},
    {"cache_size", (getter)KModel_get_nc, NULL, "length of the Af cache", NULL},
    {NULL, NULL, NULL, NULL, NULL}
};

static PyTypeObject KModelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "vm_core.model._vmkernel.KernelModel",
    .tp_basicsize = sizeof(KModel),
    .tp_dealloc = (destructor)KModel_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "KernelModel(G, TP, UT, UP, UTHR): a model of the C kernel (arrays copied)",
    .tp_methods = KModel_methods,
    .tp_getset = KModel_getset,
    .tp_init = (initproc)KModel_init,
    .tp_new = PyType_GenericNew,
};

/* ======================================================================
 * KernelSim: a vm_sim (state + work buffers of one running model)
 * ====================================================================== */
typedef struct {
    PyObject_HEAD
    KModel *model;
    vm_sim *s;
} KSim;

static void KSim_dealloc(KSim *self)
{
    vm_sim_free(self->s);
    Py_XDECREF(self->model);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int KSim_init(KSim *self, PyObject *args, PyObject *kw)
{
    static char *kwl[] = {"model", "hmax", NULL};
    PyObject *om;
    double hmax;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!d", kwl, &KModelType, &om, &hmax))
        return -1;
    if (!km_ready((KModel *)om)) return -1;
    if (!(hmax > 0.0 && isfinite(hmax))) {
        PyErr_Format(PyExc_ValueError, "hmax: must be a positive finite number (got %R)",
                     PyTuple_GET_ITEM(args, 1));
        return -1;
    }
    vm_sim_free(self->s);
    self->s = NULL;
    Py_XDECREF(self->model);
    Py_INCREF(om);
    self->model = (KModel *)om;
    self->s = vm_sim_new(self->model->m, hmax);
    if (!self->s) { PyErr_NoMemory(); return -1; }
    return 0;
}

static int ks_ready(KSim *self)
{
    if (!self->s) { PyErr_SetString(PyExc_ValueError, "sim: not initialised"); return 0; }
    return 1;
}

/* reset(lmt_cm, u, f, exact) -> Fse */
static PyObject *KSim_reset(KSim *self, PyObject *args)
{
    double l, u, f;
    int exact;
    if (!ks_ready(self)) return NULL;
    if (!PyArg_ParseTuple(args, "dddp", &l, &u, &f, &exact)) return NULL;
    return PyFloat_FromDouble(vm_sim_reset(self->s, l, u, f, exact));
}

/* advance(dt, lmt_cm, u, f) -> Fse: the step() hot path, no allocation but
 * the result */
static PyObject *KSim_advance(KSim *self, PyObject *const *a, Py_ssize_t n)
{
    double dt, l, u, f;
    if (n != 4) { PyErr_SetString(PyExc_TypeError, "advance(dt, lmt_cm, u, f)"); return NULL; }
    dt = PyFloat_AsDouble(a[0]);
    l = PyFloat_AsDouble(a[1]);
    u = PyFloat_AsDouble(a[2]);
    f = PyFloat_AsDouble(a[3]);
    if ((dt == -1.0 || l == -1.0 || u == -1.0 || f == -1.0) && PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(vm_sim_advance(self->s, dt, l, u, f));
}

/* run(t, lmt_cm, u, f, out_f, out_L, out_V): the GIL released */
static PyObject *KSim_run(KSim *self, PyObject *const *a, Py_ssize_t na)
{
    static const char *names[] = {"time", "length", "activation", "frequency",
                                  "out_force", "out_length", "out_velocity"};
    Py_buffer b[7];
    Py_ssize_t n = -1;
    int k, got = 0;
    PyObject *res = NULL;
    if (!ks_ready(self)) return NULL;
    if (na != 7) {
        PyErr_SetString(PyExc_TypeError, "run(t, lmt, u, f, out_f, out_L, out_V)");
        return NULL;
    }
    for (k = 0; k < 7; k++) {
        if (get_f64(a[k], names[k], n, k >= 4, &b[k])) goto done;
        got++;
        if (k == 0) n = b[0].len / 8;
    }
    if (n < 1 || n > INT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "time: between 1 and 2**31 - 1 rows are needed");
        goto done;
    }
    {
        vm_sim *s = self->s;
        Py_BEGIN_ALLOW_THREADS
        vm_sim_run(s, (int)n, (double *)b[0].buf, (double *)b[1].buf, (double *)b[2].buf,
                   (double *)b[3].buf, (double *)b[4].buf, (double *)b[5].buf,
                   (double *)b[6].buf);
        Py_END_ALLOW_THREADS
    }
    Py_INCREF(Py_None);
    res = Py_None;
done:
    for (k = 0; k < got; k++) PyBuffer_Release(&b[k]);
    return res;
}

/* The four parts of a sim's state (y, plan, cache, last inputs): their
 * lengths and where they live; get_state and set_state copy them. */
static void state_parts(vm_sim *s, Py_ssize_t sz[4], double *part[4])
{
    const vm_model *m = vm_sim_model(s);
    sz[0] = vm_state_size(m); sz[1] = VM_PLAN_SIZE; sz[2] = vm_cache_size(m); sz[3] = 3;
    part[0] = vm_sim_y(s); part[1] = vm_sim_plan(s);
    part[2] = vm_sim_cache(s); part[3] = vm_sim_last(s);
}

/* get_state(y, plan, cache, last): copies the state out */
static PyObject *KSim_get_state(KSim *self, PyObject *const *a, Py_ssize_t na)
{
    Py_buffer b[4];
    Py_ssize_t sz[4];
    double *src[4];
    static const char *names[] = {"y", "plan", "cache", "last"};
    int k, got = 0;
    PyObject *res = NULL;
    if (!ks_ready(self)) return NULL;
    if (na != 4) { PyErr_SetString(PyExc_TypeError, "get_state(y, plan, cache, last)"); return NULL; }
    state_parts(self->s, sz, src);
    for (k = 0; k < 4; k++) {
        if (get_f64(a[k], names[k], sz[k], 1, &b[k])) goto done;
        got++;
    }
    for (k = 0; k < 4; k++) memcpy(b[k].buf, src[k], sizeof(double) * (size_t)sz[k]);
    Py_INCREF(Py_None);
    res = Py_None;
done:
    for (k = 0; k < got; k++) PyBuffer_Release(&b[k]);
    return res;
}

/* set_state(y, plan, cache, last): every array's length against this model
 * and every value finite, before anything is copied in */
static PyObject *KSim_set_state(KSim *self, PyObject *const *a, Py_ssize_t na)
{
    Py_buffer b[4];
    Py_ssize_t sz[4];
    double *dst[4];
    static const char *names[] = {"state y", "state plan", "state cache", "state last"};
    int k, got = 0;
    PyObject *res = NULL;
    if (!ks_ready(self)) return NULL;
    if (na != 4) { PyErr_SetString(PyExc_TypeError, "set_state(y, plan, cache, last)"); return NULL; }
    state_parts(self->s, sz, dst);
    for (k = 0; k < 4; k++) {
        if (get_f64(a[k], names[k], sz[k], 0, &b[k])) goto done;
        got++;
        if (check_finite(&b[k], names[k])) goto done;
    }
    for (k = 0; k < 4; k++) memcpy(dst[k], b[k].buf, sizeof(double) * (size_t)sz[k]);
    Py_INCREF(Py_None);
    res = Py_None;
done:
    for (k = 0; k < got; k++) PyBuffer_Release(&b[k]);
    return res;
}

static PyObject *KSim_get_L(KSim *self, void *c) { (void)c; if (!ks_ready(self)) return NULL; return PyFloat_FromDouble(vm_sim_L(self->s)); }
static PyObject *KSim_get_V(KSim *self, void *c) { (void)c; if (!ks_ready(self)) return NULL; return PyFloat_FromDouble(vm_sim_V(self->s)); }
static PyObject *KSim_get_force(KSim *self, void *c) { (void)c; if (!ks_ready(self)) return NULL; return PyFloat_FromDouble(vm_sim_force(self->s)); }
static PyObject *KSim_get_model(KSim *self, void *c) { (void)c; if (!ks_ready(self)) return NULL; Py_INCREF(self->model); return (PyObject *)self->model; }

static PyMethodDef KSim_methods[] = {
    {"reset", (PyCFunction)KSim_reset, METH_VARARGS,
     "reset(lmt_cm, u, f, exact) -> Fse: the initial state at this length"},
    {"advance", (PyCFunction)(void (*)(void))KSim_advance, METH_FASTCALL,
     "advance(dt, lmt_cm, u, f) -> Fse: one input interval, inputs linear from the previous ones"},
    {"run", (PyCFunction)(void (*)(void))KSim_run, METH_FASTCALL,
     "run(t, lmt_cm, u, f, out_f, out_L, out_V): over input rows (the state at t[0])"},
    {"get_state", (PyCFunction)(void (*)(void))KSim_get_state, METH_FASTCALL,
     "get_state(y, plan, cache, last): copy the state into these arrays"},
    {"set_state", (PyCFunction)(void (*)(void))KSim_set_state, METH_FASTCALL,
     "set_state(y, plan, cache, last): restore (lengths and finiteness checked)"},
    {NULL, NULL, 0, NULL}
};

static PyGetSetDef KSim_getset[] = {
    {"L", (getter)KSim_get_L, NULL, "fascicle length (L0)", NULL},
    {"V", (getter)KSim_get_V, NULL, "fascicle velocity (L0/s)", NULL},
    {"force", (getter)KSim_get_force, NULL, "Fse (F0) at the previous inputs", NULL},
    {"model", (getter)KSim_get_model, NULL, "the KernelModel", NULL},
    {NULL, NULL, NULL, NULL, NULL}
};

static PyTypeObject KSimType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "vm_core.model._vmkernel.KernelSim",
    .tp_basicsize = sizeof(KSim),
    .tp_dealloc = (destructor)KSim_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "KernelSim(model, hmax): the running state of a KernelModel (fast scheme)",
    .tp_methods = KSim_methods,
    .tp_getset = KSim_getset,
    .tp_init = (initproc)KSim_init,
    .tp_new = PyType_GenericNew,
};

/* batch_run(sims, t, LG, UG, FG, OUT, OUTL, OUTV, threads): every sim at
 * t[0]; inputs of n values (one row shared by all) or M * n (row-major, one
 * row per model); outputs M * n; the GIL released */
static PyObject *batch_run(PyObject *mod, PyObject *const *a, Py_ssize_t na)
{
    static const char *names[] = {"time", "length", "activation", "frequency",
                                  "out_force", "out_length", "out_velocity"};
    PyObject *seq = NULL, *res = NULL;
    Py_buffer b[7];
    Py_ssize_t M, n = -1, k;
    size_t stride[3];
    vm_sim **sims = NULL;
    int got = 0, threads, rc;
    (void)mod;
    if (na != 9) {
        PyErr_SetString(PyExc_TypeError, "batch_run(sims, t, LG, UG, FG, OUT, OUTL, OUTV, threads)");
        return NULL;
    }
    threads = (int)PyLong_AsLong(a[8]);
    if (threads == -1 && PyErr_Occurred()) return NULL;
    seq = PySequence_Fast(a[0], "sims: expected a sequence of KernelSim");
    if (!seq) return NULL;
    M = PySequence_Fast_GET_SIZE(seq);
    sims = (vm_sim **)PyMem_Malloc(sizeof(vm_sim *) * (size_t)(M > 0 ? M : 1));
    if (!sims) { PyErr_NoMemory(); goto done; }
    for (k = 0; k < M; k++) {
        PyObject *o = PySequence_Fast_GET_ITEM(seq, k);
        if (!PyObject_TypeCheck(o, &KSimType) || !((KSim *)o)->s) {
            PyErr_Format(PyExc_ValueError, "sims: item %zd is not a KernelSim", k);
            goto done;
        }
        sims[k] = ((KSim *)o)->s;
    }
    for (k = 0; k < M; k++) {      /* a sim twice would race with itself */
        Py_ssize_t q;
        for (q = 0; q < k; q++)
            if (sims[q] == sims[k]) {
                PyErr_Format(PyExc_ValueError, "sims: item %zd repeats item %zd", k, q);
                goto done;
            }
    }
    if (get_f64(a[1], names[0], -1, 0, &b[0])) goto done;
    got = 1;
    n = b[0].len / 8;
    for (k = 1; k < 7; k++) {
        if (get_f64(a[1 + k], names[k], k >= 4 ? M * n : -1, k >= 4, &b[k])) goto done;
        got++;
        if (k < 4) {
            Py_ssize_t len = b[k].len / 8;
            if (len == n) stride[k - 1] = 0;
            else if (len == M * n) stride[k - 1] = (size_t)n;
            else {
                PyErr_Format(PyExc_ValueError, "%s: expected %zd or %zd values, got %zd",
                             names[k], n, M * n, len);
                goto done;
            }
        }
    }
    if (n < 1 || n > INT32_MAX || M > INT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "time: between 1 and 2**31 - 1 rows are needed");
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    rc = vm_batch_run_strided((int)M, sims, (int)n, (double *)b[0].buf, (double *)b[1].buf,
                              stride[0], (double *)b[2].buf, stride[1], (double *)b[3].buf,
                              stride[2], (double *)b[4].buf, (double *)b[5].buf,
                              (double *)b[6].buf, threads);
    Py_END_ALLOW_THREADS
    (void)rc;
    Py_INCREF(Py_None);
    res = Py_None;
done:
    for (k = 0; k < got; k++) PyBuffer_Release(&b[k]);
    PyMem_Free(sims);
    Py_XDECREF(seq);
    return res;
}

static PyMethodDef module_methods[] = {
    {"batch_run", (PyCFunction)(void (*)(void))batch_run, METH_FASTCALL,
     "batch_run(sims, t, LG, UG, FG, OUT, OUTL, OUTV, threads)"},
    {NULL, NULL, 0, NULL}
};

static struct PyModuleDef moddef = {
    PyModuleDef_HEAD_INIT, "_vmkernel",
    "The Virtual Muscle C kernel (vm_core/model/csrc), bound to Python.", -1,
    module_methods, NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit__vmkernel(void)
{
    PyObject *m;
    if (PyType_Ready(&KModelType) < 0 || PyType_Ready(&KSimType) < 0) return NULL;
    m = PyModule_Create(&moddef);
    if (!m) return NULL;
    Py_INCREF(&KModelType);
    Py_INCREF(&KSimType);
    if (PyModule_AddObject(m, "KernelModel", (PyObject *)&KModelType) < 0
        || PyModule_AddObject(m, "KernelSim", (PyObject *)&KSimType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    PyModule_AddIntConstant(m, "NG", VM_NG);
    PyModule_AddIntConstant(m, "NTP", VM_NTP);
    PyModule_AddIntConstant(m, "PLAN_SIZE", VM_PLAN_SIZE);
    PyModule_AddIntConstant(m, "VERSION", VM_KERNEL_VERSION);
    return m;
}
