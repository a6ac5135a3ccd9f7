/* The simulation object, runs over input rows and the threaded batch. */
#include <stdlib.h>
#include <string.h>
#include "vm_internal.h"

#if !defined(_WIN32)
#include <pthread.h>
#else
#include <windows.h>
#endif

vm_sim *vm_sim_new(const vm_model *m, double hmax)
{
    vm_sim *s;
    int nt;
    if (!m || !(hmax > 0.0)) return NULL;
    nt = m->nt;
    s = (vm_sim *)calloc(1, sizeof(vm_sim));
    if (!s) return NULL;
    s->m = m;
    s->hmax = hmax;
    s->y = (double *)calloc((size_t)vm_state_size(m), sizeof(double));
    s->A = (double *)calloc((size_t)vm_cache_size(m), sizeof(double));
    s->dA = (double *)calloc((size_t)(12 * nt), sizeof(double));
    if (!s->y || !s->A || !s->dA) {
        vm_sim_free(s);
        return NULL;
    }
    s->C = s->dA + 2 * nt;
    s->dC = s->C + 2 * nt;
    s->Yw = s->dC + 2 * nt;
    s->P = s->Yw + 3 * nt;
    return s;
}

void vm_sim_free(vm_sim *s)
{
    if (!s) return;
    free(s->y);
    free(s->A);
    free(s->dA);
    free(s);
}

const vm_model *vm_sim_model(const vm_sim *s) { return s->m; }
double *vm_sim_y(vm_sim *s) { return s->y; }
double *vm_sim_plan(vm_sim *s) { return s->plan; }
double *vm_sim_cache(vm_sim *s) { return s->A; }
double *vm_sim_last(vm_sim *s) { return s->last; }
double vm_sim_L(const vm_sim *s) { return s->y[0]; }
double vm_sim_V(const vm_sim *s) { return s->y[1]; }

double vm_sim_force(const vm_sim *s)
{
    double d;
    return vm_tendon(s->m->G, s->last[0], s->y[0], &d);
}

double vm_sim_reset(vm_sim *s, double lmt_cm, double u, double f, int exact)
{
    vm_init_state(s->m, lmt_cm, exact, s->y);
    memset(s->plan, 0, sizeof(s->plan));
    memset(s->A, 0, sizeof(double) * (size_t)vm_cache_size(s->m));
    s->last[0] = lmt_cm;
    s->last[1] = u;
    s->last[2] = f;
    return vm_sim_force(s);
}

double vm_sim_advance(vm_sim *s, double dt, double lmt_cm, double u, double f)
{
    double fse = vm_fast_advance(s->m, dt, s->last[0], lmt_cm, s->last[1], u, s->last[2], f,
                                 s->y, s->hmax, s->A, s->dA, s->C, s->dC, s->Yw, s->P,
                                 s->plan);
    s->last[0] = lmt_cm;
    s->last[1] = u;
    s->last[2] = f;
    return fse;
}

void vm_sim_run(vm_sim *s, int n, const double *t, const double *lmt, const double *u,
                const double *f, double *out_f, double *out_L, double *out_V)
{
    int k;
    if (n < 1) return;
    s->last[0] = lmt[0];
    s->last[1] = u[0];
    s->last[2] = f[0];
    if (out_f) out_f[0] = vm_sim_force(s);
    if (out_L) out_L[0] = s->y[0];
    if (out_V) out_V[0] = s->y[1];
    for (k = 1; k < n; k++) {
        double fse = vm_sim_advance(s, t[k] - t[k - 1], lmt[k], u[k], f[k]);
        if (out_f) out_f[k] = fse;
        if (out_L) out_L[k] = s->y[0];
        if (out_V) out_V[k] = s->y[1];
    }
}

/* ---- batch: workers take the next model from a shared counter ---- */
typedef struct {
    int M, n;
    vm_sim *const *sims;
    const double *t, *LG, *UG, *FG;
    size_t sL, sU, sF;
    double *OUT, *OUTL, *OUTV;
    int next;
#if !defined(_WIN32)
    pthread_mutex_t lock;
#else
    CRITICAL_SECTION lock;
#endif
} batch_job;

static int batch_take(batch_job *b)
{
    int k;
#if !defined(_WIN32)
    pthread_mutex_lock(&b->lock);
#else
    EnterCriticalSection(&b->lock);
#endif
    k = b->next++;
#if !defined(_WIN32)
    pthread_mutex_unlock(&b->lock);
#else
    LeaveCriticalSection(&b->lock);
#endif
    return k;
}

static void batch_one(batch_job *b, int k)
{
    size_t o = (size_t)k * (size_t)b->n;
    vm_sim_run(b->sims[k], b->n, b->t, b->LG + (size_t)k * b->sL, b->UG + (size_t)k * b->sU,
               b->FG + (size_t)k * b->sF,
               b->OUT ? b->OUT + o : NULL, b->OUTL ? b->OUTL + o : NULL,
               b->OUTV ? b->OUTV + o : NULL);
}

static void batch_work(batch_job *b)
{
    int k;
    while ((k = batch_take(b)) < b->M) batch_one(b, k);
}

#if !defined(_WIN32)
static void *batch_thread(void *arg) { batch_work((batch_job *)arg); return NULL; }
#else
static DWORD WINAPI batch_thread(LPVOID arg) { batch_work((batch_job *)arg); return 0; }
#endif

int vm_batch_run(int M, vm_sim *const *sims, int n, const double *t, const double *LG,
                 const double *UG, const double *FG, double *OUT, double *OUTL, double *OUTV,
                 int threads)
{
    return vm_batch_run_strided(M, sims, n, t, LG, (size_t)n, UG, (size_t)n, FG, (size_t)n,
                                OUT, OUTL, OUTV, threads);
}

int vm_batch_run_strided(int M, vm_sim *const *sims, int n, const double *t,
                         const double *LG, size_t sL, const double *UG, size_t sU,
                         const double *FG, size_t sF, double *OUT, double *OUTL,
                         double *OUTV, int threads)
{
    batch_job b;
    int k, started = 0, rc = VM_OK;
    if (M <= 0 || n < 1) return VM_OK;
    if (threads > M) threads = M;
    b.M = M; b.n = n; b.sims = sims; b.t = t; b.LG = LG; b.UG = UG; b.FG = FG;
    b.sL = sL; b.sU = sU; b.sF = sF;
    b.OUT = OUT; b.OUTL = OUTL; b.OUTV = OUTV; b.next = 0;
    if (threads <= 1) {
        for (k = 0; k < M; k++) batch_one(&b, k);
        return VM_OK;
    }
#if !defined(_WIN32)
    {
        pthread_t *th = (pthread_t *)malloc(sizeof(pthread_t) * (size_t)(threads - 1));
        if (!th || pthread_mutex_init(&b.lock, NULL) != 0) {
            free(th);
            for (k = 0; k < M; k++) batch_one(&b, k);
            return VM_ERR_NOMEM;
        }
        for (k = 0; k < threads - 1; k++) {
            if (pthread_create(&th[k], NULL, batch_thread, &b) != 0) { rc = VM_ERR_NOMEM; break; }
            started++;
        }
        batch_work(&b);          /* the calling thread works too */
        for (k = 0; k < started; k++) pthread_join(th[k], NULL);
        pthread_mutex_destroy(&b.lock);
        free(th);
    }
#else
    {
        HANDLE *th = (HANDLE *)malloc(sizeof(HANDLE) * (size_t)(threads - 1));
        if (!th) {
            for (k = 0; k < M; k++) batch_one(&b, k);
            return VM_ERR_NOMEM;
        }
        InitializeCriticalSection(&b.lock);
        for (k = 0; k < threads - 1; k++) {
            th[k] = CreateThread(NULL, 0, batch_thread, &b, 0, NULL);
            if (!th[k]) { rc = VM_ERR_NOMEM; break; }
            started++;
        }
        batch_work(&b);
        if (started > 0) WaitForMultipleObjects((DWORD)started, th, TRUE, INFINITE);
        for (k = 0; k < started; k++) CloseHandle(th[k]);
        DeleteCriticalSection(&b.lock);
        free(th);
    }
#endif
    return rc;
}
