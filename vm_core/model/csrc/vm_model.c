/* The model object, the passive equilibrium and the initial state (SPEC 4). */
#include <stdlib.h>
#include <string.h>
#include "vm_internal.h"

#define VM_EQ_BISECT_MAX 200     /* bisection iterations of the passive equilibrium */
#define VM_EQ_BISECT_TOL 1e-15   /* L0 */
#define VM_EQ_NEWTON 5           /* Newton polish iterations */
#define VM_EQ_LO 1e-4            /* L0: the bracket's lower end */

static int all_finite(const double *x, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!(x[k] == x[k]) || x[k] - x[k] != 0.0) return 0;
    return 1;
}

vm_model *vm_model_new(int nt, int nu, const double *G, const double *TP,
                       const int64_t *ut, const double *up, const double *uthr,
                       int *err, int *bad)
{
    vm_model *m;
    int j, strat;
    if (err) *err = VM_OK;
    if (bad) *bad = -1;
    if (nt < 1 || nu < 0 || !G || !TP || (nu > 0 && (!ut || !up || !uthr))) {
        if (err) *err = VM_ERR_ARG;
        return NULL;
    }
    for (j = 0; j < nu; j++) {
        if (ut[j] < 0 || ut[j] >= nt) {
            if (err) *err = VM_ERR_INDEX;
            if (bad) *bad = j;
            return NULL;
        }
    }
    if (!all_finite(G, VM_NG) || !all_finite(TP, (size_t)nt * VM_NTP)
        || !all_finite(up, (size_t)nu) || !all_finite(uthr, (size_t)nu)) {
        if (err) *err = VM_ERR_VALUE;
        return NULL;
    }
    strat = (int)G[VM_G_STRAT];
    if (strat < VM_S_BC || strat > VM_S_FES || (double)strat != G[VM_G_STRAT]) {
        if (err) *err = VM_ERR_VALUE;
        return NULL;
    }
    m = (vm_model *)calloc(1, sizeof(vm_model));
    if (!m) { if (err) *err = VM_ERR_NOMEM; return NULL; }
    m->nt = nt;
    m->nu = nu;
    m->strat = strat;
    memcpy(m->G, G, sizeof(m->G));
    m->q.iL0T = 1.0 / G[VM_G_L0T];
    m->q.ikT = 1.0 / G[VM_G_KT];
    m->q.cTkT = G[VM_G_CT] * G[VM_G_KT];
    m->q.dT = -G[VM_G_CT] * G[VM_G_L0] / G[VM_G_L0T];
    m->q.iLmax = 1.0 / G[VM_G_LMAX];
    m->q.ik1 = 1.0 / G[VM_G_K1];
    m->q.c1k1 = G[VM_G_C1] * G[VM_G_K1];
    m->q.c1L = G[VM_G_C1] / G[VM_G_LMAX];
    m->TP = (double *)malloc(sizeof(double) * (size_t)nt * VM_NTP);
    m->ut = (int *)malloc(sizeof(int) * (size_t)(nu > 0 ? nu : 1));
    m->up = (double *)malloc(sizeof(double) * (size_t)(nu > 0 ? nu : 1));
    m->uthr = (double *)malloc(sizeof(double) * (size_t)(nu > 0 ? nu : 1));
    m->ukk = (double *)malloc(sizeof(double) * (size_t)(nu > 0 ? nu : 1));
    m->run = (int *)malloc(sizeof(int) * (size_t)(nu + 1));
    if (!m->TP || !m->ut || !m->up || !m->uthr || !m->ukk || !m->run) {
        vm_model_free(m);
        if (err) *err = VM_ERR_NOMEM;
        return NULL;
    }
    memcpy(m->TP, TP, sizeof(double) * (size_t)nt * VM_NTP);
    for (j = 0; j < nu; j++) {
        m->ut[j] = (int)ut[j];
        m->up[j] = up[j];
        m->uthr[j] = uthr[j];
        if (uthr[j] < 1.0) {
            const double *tp = m->TP + (size_t)ut[j] * VM_NTP;
            m->ukk[j] = (tp[VM_T_FMAX] - tp[VM_T_FMIN]) / (1.0 - uthr[j]);
        } else {
            m->ukk[j] = 0.0;
        }
    }
    /* the runs (units_pass): consecutive units of one type, at most VM_RUN */
    m->nrun = 0;
    for (j = 0; j < nu; ) {
        const int jmax = nu - j < VM_RUN ? nu : j + VM_RUN;
        m->run[m->nrun++] = j;
        for (j++; j < jmax && m->ut[j] == m->ut[j - 1]; j++) {}
    }
    m->run[m->nrun] = nu;
    return m;
}

void vm_model_free(vm_model *m)
{
    if (!m) return;
    free(m->TP);
    free(m->ut);
    free(m->up);
    free(m->uthr);
    free(m->ukk);
    free(m->run);
    free(m);
}

int vm_model_nt(const vm_model *m) { return m->nt; }
int vm_model_nu(const vm_model *m) { return m->nu; }
int vm_model_strategy(const vm_model *m) { return m->strat; }
double vm_model_f0(const vm_model *m) { return m->G[VM_G_F0]; }
int vm_state_size(const vm_model *m) { return 3 + m->nt + 4 * m->nu; }
int vm_cache_size(const vm_model *m) { return (VM_UNIT_OFF + 4) * m->nt + 4 * m->nu; }

double vm_tendon_force(const vm_model *m, double lmt_cm, double L)
{
    double d;
    return vm_tendon(m->G, lmt_cm, L, &d);
}

/* L solving Fse = Fpe1 at V = 0 (all units off, SPEC 4 "exact passive
 * equilibrium"): bisection, then a Newton polish inside the bracket */
double vm_passive_equilibrium(const vm_model *m, double lmt)
{
    const double *G = m->G;
    double lo = VM_EQ_LO, hi = 2.0 * lmt / G[VM_G_L0] + 1.0, L, d1, d2;
    int it;
    if (hi < 5.0) hi = 5.0;
    for (it = 0; it < VM_EQ_BISECT_MAX; it++) {
        double mid = 0.5 * (lo + hi);
        double fs = vm_tendon(G, lmt, mid, &d1);
        double fp = vm_pe1(G, mid, 0.0, &d2);
        if (fs - fp > 0.0) lo = mid;
        else hi = mid;
        if (hi - lo < VM_EQ_BISECT_TOL) break;
    }
    L = 0.5 * (lo + hi);
    for (it = 0; it < VM_EQ_NEWTON; it++) {
        double dfs, dfp, r, d, Ln;
        double fs = vm_tendon(G, lmt, L, &dfs);
        double fp = vm_pe1(G, L, 0.0, &dfp);
        r = fs - fp;
        d = dfs - dfp;
        if (d == 0.0) break;
        Ln = L - r / d;
        if (!(Ln > lo - 1e-9 && Ln < hi + 1e-9)) break;
        L = Ln;
    }
    return L;
}

/* SPEC 4: N = -L0T (kT/k1 Lr1 - LrT - kT ln(c1 k1/(cT kT)));
 * L(0) = (Lmt0 - N) / (L0 (1 + (kT/k1) L0T/(Lmax L0))) */
double vm_closed_form_L(const vm_model *m, double lmt)
{
    const double *G = m->G;
    double kT = G[VM_G_KT], k1 = G[VM_G_K1], L0T = G[VM_G_L0T], L0 = G[VM_G_L0];
    double N = -L0T * (kT / k1 * G[VM_G_LR1] - G[VM_G_LRT]
                       - kT * log(G[VM_G_C1] * k1 / (G[VM_G_CT] * kT)));
    return (lmt - N) / (L0 * (1.0 + (kT / k1) * L0T / (G[VM_G_LMAX] * L0)));
}

/* SPEC 4 initial state: V = 0; f_int = f_eff = 0; S = the unit's aS1; Y = 1;
 * Leff = 1; Ueff = 0 */
void vm_init_state(const vm_model *m, double lmt, int exact, double *y)
{
    int nt = m->nt, i, j;
    memset(y, 0, sizeof(double) * (size_t)vm_state_size(m));
    y[0] = exact ? vm_passive_equilibrium(m, lmt) : vm_closed_form_L(m, lmt);
    for (i = 0; i < nt; i++) y[3 + i] = 1.0;
    for (j = 0; j < m->nu; j++) {
        int k = 3 + nt + 4 * j;
        y[k + 2] = m->TP[m->ut[j] * VM_NTP + VM_T_AS1];
        y[k + 3] = 1.0;
    }
}
