/* The fast fixed-step scheme (SPEC 5): staggered Strang splitting.
 *
 * One pass over the units per internal step advances their filters (rise and
 * fall cascade, sag, yield, effective length, Ueff) exactly with time
 * constants frozen, from the middle of the previous step to the middle of
 * this one, with the activation exact in its two linear pieces around the
 * sample; the same pass gathers each fiber type's force coefficients for the
 * (L, V) solve (linear in time and in L). The stiff (L, V) pair is then
 * advanced by an L-stable SDIRK2 with Newton on the 2x2 system, with
 * substeps where its error estimate asks for them. Recruitment thresholds,
 * the rise/fall switch and the sag switch are located within a step.
 * Where the tendon goes slack (a free flight of the fascicle that ends in an
 * impact on the taut tendon) the (L, V) error is held to a tighter tolerance
 * that also counts velocity errors, and an impact refines the steps after
 * it further (a flight regime, VM_SLACK_SG). The unit side has an estimate
 * of its own (unit_defect): over its tolerance it refines the next input
 * intervals and, where it asks for a much finer step, the rest of the
 * current one. */
#include <string.h>
#include "vm_internal.h"

#define VM_GAMMA 0.29289321881345254   /* SDIRK2: 1 - 1/sqrt(2) */
#define VM_A0_SCALE ((1.0 - VM_GAMMA) / VM_GAMMA)   /* the velocity estimate's first
                                   stage against the start, scaled to the stages' spacing */

/* ---- exact unit filter pieces (SPEC 4 "rise and fall") ---- */

/* f_int' = (g - f_int)/T, f_eff' = (f_int - f_eff)/T over tau, target
 * g = g0 + sl t linear in time, T constant; x = tau/T, a = exp(-x) given */
VM_INLINE void cascade_a(double *fint, double *feff, double g0, double sl, double T,
                         double tau, double x, double a)
{
    double sT = sl * T;
    double d1 = *fint - (g0 - sT);
    double d2 = *feff - (g0 - 2.0 * sT);
    double g1 = g0 + sl * tau;
    *fint = d1 * a + g1 - sT;
    *feff = (d2 + d1 * x) * a + g1 - 2.0 * sT;
}

/* cascade_a with no target (g = 0: a unit not recruited, decaying) */
VM_INLINE void cascade_decay(double *fint, double *feff, double x, double a)
{
    *feff = (*feff + *fint * x) * a;
    *fint = *fint * a;
}

VM_INLINE void cascade(double *fint, double *feff, double g0, double sl, double T, double tau)
{
    double x = tau / T;
    cascade_a(fint, feff, g0, sl, T, tau, x, vm_exp(-x));
}

/* a decay reusable by the next piece of the same length: T, x = tau/T, exp(-x)
 * (T = 0: none) */
typedef struct { double T, x, a; } decay;

/* cascade over tau with Tf = Trise while f_int >= f_eff, else Tfall; a change
 * of branch within tau located by linear interpolation of f_int - f_eff and
 * the rest of tau integrated on the other branch. A known decay *dk of the
 * same T is reused; *dk is updated (T = 0 after a branch change). */
VM_INLINE void cascade_m(double *fint, double *feff, double g0, double sl, double Trise,
                         double Tfall, double tau, decay *dk)
{
    double fi = *fint, fe = *feff, d0 = fi - fe, d1, ts, T, T2, x, a;
    int rise = d0 >= 0.0;
    T = rise ? Trise : Tfall;
    if (T < VM_TF_MIN) T = VM_TF_MIN;
    if (T == dk->T) { x = dk->x; a = dk->a; }
    else { x = tau / T; a = vm_exp(-x); }
    cascade_a(&fi, &fe, g0, sl, T, tau, x, a);
    d1 = fi - fe;
    if ((d1 >= 0.0) == rise) {
        *fint = fi; *feff = fe;
        dk->T = T; dk->x = x; dk->a = a;
        return;
    }
    ts = tau * d0 / (d0 - d1);
    fi = *fint; fe = *feff;
    cascade(&fi, &fe, g0, sl, T, ts);
    T2 = rise ? Tfall : Trise;
    if (T2 < VM_TF_MIN) T2 = VM_TF_MIN;
    cascade(&fi, &fe, g0 + sl * ts, sl, T2, tau - ts);
    *fint = fi; *feff = fe;
    dk->T = 0.0; dk->x = 0.0; dk->a = 1.0;
}

/* cascade_m with no decay to reuse */
VM_INLINE void cascade_sw(double *fint, double *feff, double g0, double sl, double Trise,
                          double Tfall, double tau)
{
    decay none = {0.0, 0.0, 1.0};
    cascade_m(fint, feff, g0, sl, Trise, Tfall, tau, &none);
}

/* Af = 1 - exp(-x^nf) for x > 0 (SPEC 4): Af, 1 - Af, q = x^nf, log x.
 * 1 - Af = exp(-q) directly and Af as its complement: Af's absolute error
 * stays below 2e-16 (its relative error is large only where Af itself is
 * below 1e-12, far below anything the force can show), and exp is about
 * three times cheaper than expm1 */
VM_INLINE double af_from_x(double x, double nf, double *om, double *q, double *lz)
{
    double arg;
    *lz = log(x);
    arg = nf * *lz;
    if (arg > VM_EXP_MAX) arg = VM_EXP_MAX;
    *q = vm_exp(arg);
    *om = vm_exp(-*q);
    return 1.0 - *om;
}

/* Af and 1 - Af of one unit from f_eff, S, Y (SPEC 4): nf at the unit's own
 * effective length leff (Brown & Cheng), else the type's nf_t with
 * inv_t = 1/(af nf_t). (0, 1) when the unit does not fire. */
VM_INLINE double unit_af(int bc, double fe, double Su, double Yu, double leff,
                         const double *tp, double nf_t, double inv_t, double *om)
{
    double nfu, x, q, lz, dn;
    if (fe <= 0.0 || Su <= 0.0 || Yu <= 0.0) { *om = 1.0; return 0.0; }
    if (bc) {
        nfu = vm_type_nf(tp, leff > VM_LCLAMP_LO ? leff : VM_LCLAMP_LO, &dn);
        x = Yu * Su * fe / (tp[VM_T_AF] * nfu);
    } else {
        nfu = nf_t;
        x = Yu * Su * fe * inv_t;
    }
    return af_from_x(x, nfu, om, &q, &lz);
}

/* per-type constants of one unit pass */
typedef struct {
    const double *tp;
    double tfr, tf2, tf3, tf4, nf_t, inv_t, fmin;
    int hs, hy;               /* the type has sag, yield */
    double Ya, Yn;            /* Y over the interval (its middle), at its end */
    double iTS, eS, aS1, aS2; /* sag: 1/TS, exp(-tau/TS), its two targets */
    double eL, iTL;           /* effective length: 2 tau/TL, 1/TL */
    double fenv_a, fenv_n;    /* FES: f/f0.5 over the interval, at its end */
    double fenv_s;            /* FES: f/f0.5 at the interval's start */
    double dnf_t, dY;         /* dnf_t/dL, dY/dt at the end */
} type_consts;

/* a natural strategy's rise time constant (SPEC 4) for the unit with
 * threshold thr and envelope slope kk at activation u: Tf1 L^2 + Tf2 f_env,
 * f_env = fmin + kk (u - thr) while recruited, else 0 */
VM_INLINE double rise_T(const type_consts *tc, double kk, double u, double thr)
{
    return (u >= thr && thr < 1.0) ? tc->tfr + tc->tf2 * (tc->fmin + kk * (u - thr)) : tc->tfr;
}

/* what one unit pass advances the units over, the same for every unit */
typedef struct {
    int bc, fes, nc, use_cache, same;     /* same: tau1 == tau2 */
    double tau1, tau2, tau, ua, uk, ub, su1, su2, L, Lc, dLc, dl, tx, f_adv, f_new;
    double f_rate;                        /* FES: df/dt at the new state (pps/s) */
    double f_start;                       /* FES: f at the start of the unit interval */
    double uon_n;                         /* FES: 1 while U > 0 at the end */
    double Ueff, D, dD, dUe;              /* Natural Continuous (SPEC 3) */
} pass_in;

/* A natural strategy's unit (f_int, f_eff) over one piece of linear
 * activation ua -> ub of length tau: the envelope target linear in time, its
 * threshold crossing located exactly, the rise time constant triseT while on
 * (frozen over the unit interval), tfr while off, the fall one tfall; su the
 * activation's slope, kk the envelope's slope in U. *om: 1 - Af (for the
 * effective length), updated where Af is re-evaluated. */
VM_INLINE void advance_piece(int bc, double *fint, double *feff, double Su, double Ya,
                          double leff, double ua, double ub, double su, double tau,
                          double thr, double kk, const type_consts *tc, double triseT,
                          double tfall, decay *dk, double *om)
{
    int aon, bon;
    double ts, sl, g0, fenv, af2;
    if (thr >= 1.0) {
        cascade_m(fint, feff, 0.0, 0.0, tc->tfr, tfall, tau, dk);
        return;
    }
    aon = ua >= thr;
    bon = ub >= thr;
    if (aon == bon) {
        if (aon)
            cascade_m(fint, feff, tc->fmin + kk * (ua - thr), kk * su, triseT, tfall, tau, dk);
        else
            cascade_m(fint, feff, 0.0, 0.0, tc->tfr, tfall, tau, dk);
        return;
    }
    /* the threshold is crossed at ts: two sub-pieces; Af for the second one's
     * fall branch from the state after the first */
    ts = (thr - ua) / (ub - ua) * tau;
    if (ts < 0.0) ts = 0.0;
    if (ts > tau) ts = tau;
    sl = kk * su;
    if (aon) {
        g0 = tc->fmin + kk * (ua - thr);
        fenv = g0 + 0.5 * sl * ts;
        cascade_sw(fint, feff, g0, sl, tc->tfr + tc->tf2 * fenv, tfall, ts);
        af2 = unit_af(bc, *feff, Su, Ya, leff, tc->tp, tc->nf_t, tc->inv_t, om);
        cascade_sw(fint, feff, 0.0, 0.0, tc->tfr, tc->tf3 + tc->tf4 * af2, tau - ts);
    } else {
        cascade_sw(fint, feff, 0.0, 0.0, tc->tfr, tfall, ts);
        g0 = tc->fmin;
        fenv = g0 + 0.5 * sl * (tau - ts);
        af2 = unit_af(bc, *feff, Su, Ya, leff, tc->tp, tc->nf_t, tc->inv_t, om);
        cascade_sw(fint, feff, g0, sl, tc->tfr + tc->tf2 * fenv, tc->tf3 + tc->tf4 * af2,
                   tau - ts);
    }
    dk->T = 0.0; dk->x = 0.0; dk->a = 1.0;
}

/* Natural Continuous (SPEC 3): Ueff over tau with U linear ua -> ub, exact,
 * T_U by the direction at the middle of the piece */
VM_INLINE double ueff_advance(double Ueff, double ua, double ub, double tau)
{
    double TU = 0.5 * (ua + ub) >= Ueff ? VM_TU_RISE : VM_TU_FALL;
    double sT = (ub - ua) / tau * TU;
    return (Ueff - (ua - sT)) * vm_exp(-tau / TU) + ub - sT;
}

/* ---- stage 1: FL per fiber type at L (re-evaluated when L has moved more
 * than VM_FL_REUSE since the last evaluation, else linear from there) ---- */
static void fl_update(const vm_model *m, double L, double Lc, double dLc, double *A)
{
    const int nt = m->nt, ofl = VM_UNIT_OFF * nt + 4 * m->nu;
    int i;
    for (i = 0; i < nt; i++) {
        double lb = A[4 * nt + i];
        if (fabs(L - lb) < VM_FL_REUSE && dLc == 1.0) {
            A[ofl + 2 * i] = A[5 * nt + i] + A[ofl + 2 * i + 1] * (L - lb);
        } else {
            double dfl, fl = vm_fl(m->TP + i * VM_NTP, Lc, dLc, &dfl);
            A[4 * nt + i] = L;
            A[5 * nt + i] = fl;
            A[ofl + 2 * i] = fl;
            A[ofl + 2 * i + 1] = dfl;
        }
    }
}

/* ---- stage 2: yield per fiber type (SPEC 4, depends on V only) ----
 * Y is kept synchronous with (L, V): the (L, V) solve advances it along its
 * own substeps (yield_along), where V moves fastest (an impact, a lift-off).
 * For the unit interval (tau1 before the current time, tau2 after it) the
 * units advance with Y at the interval's middle; the new Af takes Y at its
 * end, both from the current Y and its target at the current V. The cache
 * gets Y at the middle, dY/dt at the end and Y at the end. */
VM_INLINE double yield_target(const double *tp, double V)
{
    /* (vm_yield_target with the kernel's exp) */
    return vm_yield_target_ev(tp, vm_exp(-fabs(V) / tp[VM_T_VY]));
}

static void yield_prepare(const vm_model *m, double V, double tau1, double tau2,
                          const double *y, double *A)
{
    const int nt = m->nt, oyn = (VM_UNIT_OFF + 2) * nt + 4 * m->nu;
    int i;
    for (i = 0; i < nt; i++) {
        const double *tp = m->TP + i * VM_NTP;
        if (tp[VM_T_HASYIELD] > 0.5) {
            double yo = y[3 + i], yt = yield_target(tp, V), iT = 1.0 / tp[VM_T_TY];
            double ym = yt + (yo - yt) * vm_exp(-0.5 * (tau2 - tau1) * iT);
            double yn = yt + (yo - yt) * vm_exp(-tau2 * iT);
            A[2 * nt + i] = ym;
            A[3 * nt + i] = (yt - yn) * iT;     /* dY/dt at the new state */
            A[oyn + i] = yn;
        } else {
            A[2 * nt + i] = 1.0;
            A[3 * nt + i] = 0.0;
            A[oyn + i] = 1.0;
        }
    }
}

/* Y along the (L, V) substeps of length hh (SPEC 4: Y' = (Yt(V) - Y)/TY),
 * the target linear in time between its values at each substep's ends
 * (exact for that). Yw[0, nt): Y; Yw[nt, 2nt): the target at the current
 * V; Yw[2nt, 3nt): exp(-hh/TY). yield_start fills them for V, yield_along
 * advances over one substep ending at velocity vb. */
static void yield_start(const vm_model *m, double hh, double V, const double *Y0, double *Yw)
{
    const int nt = m->nt;
    int i;
    for (i = 0; i < nt; i++) {
        const double *tp = m->TP + i * VM_NTP;
        Yw[i] = Y0[i];
        if (tp[VM_T_HASYIELD] > 0.5) {
            Yw[nt + i] = yield_target(tp, V);
            Yw[2 * nt + i] = vm_exp(-hh / tp[VM_T_TY]);
        }
    }
}

static void yield_along(const vm_model *m, double hh, double vb, double *Yw)
{
    const int nt = m->nt;
    int i;
    for (i = 0; i < nt; i++) {
        const double *tp = m->TP + i * VM_NTP;
        if (tp[VM_T_HASYIELD] > 0.5) {
            double ta = Yw[nt + i], tb = yield_target(tp, vb);
            double sT = (tb - ta) / hh * tp[VM_T_TY];
            Yw[i] = (Yw[i] - (ta - sT)) * Yw[2 * nt + i] + tb - sT;
            Yw[nt + i] = tb;
        }
    }
}

/* ---- stage 4: Af = 1 - exp(-x^nf) (SPEC 4) of nu units from the argument
 * x = U[4j] and the exponent nf = U[4j + 1] (x <= 0: Af = 0), as af_from_x computes it:
 * U[4j..] = Af, 1 - Af, nf x^nf, x^nf (ln x - 1). One transcendental function
 * per loop, so that the units' calls overlap (log -> exp -> exp of one unit
 * in series wait on each other) */
VM_FORCE_INLINE void af_pass(double *U, int nu)
{
    ptrdiff_t j;
    for (j = 0; j < nu; j++)       /* ln x (kept in U[4j + 3]) */
        if (U[4 * j] > 0.0) U[4 * j + 3] = log(U[4 * j]);
    for (j = 0; j < nu; j++)       /* q = x^nf = exp(nf ln x) (U[4j + 2]) */
        if (U[4 * j] > 0.0) {
            double arg = U[4 * j + 1] * U[4 * j + 3];
            if (arg > VM_EXP_MAX) arg = VM_EXP_MAX;
            U[4 * j + 2] = vm_exp(arg);
        }
    for (j = 0; j < nu; j++) {     /* 1 - Af = exp(-q) */
        double *u = U + 4 * j;
        if (u[0] > 0.0) {
            double nf = u[1], q = u[2], lz = u[3], om = vm_exp(-q);
            u[0] = 1.0 - om;
            u[1] = om;
            u[2] = q * nf;
            u[3] = q * (lz - 1.0);
        } else {
            u[0] = 0.0;
            u[1] = 1.0;
            u[2] = 0.0;
            u[3] = 0.0;
        }
    }
}

/* the per-type constants of fiber type i for one unit pass */
static void type_setup(const vm_model *m, int i, const pass_in *p, const double *A,
                       type_consts *tc)
{
    const double *tp = m->TP + i * VM_NTP;
    const double Lc = p->Lc;
    double dn;
    tc->tp = tp;
    tc->hs = tp[VM_T_HASSAG] > 0.5;
    tc->hy = tp[VM_T_HASYIELD] > 0.5;
    tc->Ya = A[2 * m->nt + i];
    tc->Yn = A[(VM_UNIT_OFF + 2) * m->nt + 4 * m->nu + i];   /* Y at the end (yield_prepare) */
    tc->tfr = tp[VM_T_TF1] * Lc * Lc;
    tc->tf2 = tp[VM_T_TF2];
    tc->tf3 = tp[VM_T_TF3] / Lc;
    tc->tf4 = tp[VM_T_TF4] / Lc;
    tc->nf_t = vm_type_nf(tp, Lc, &dn);
    tc->dnf_t = dn * p->dLc;
    tc->dY = A[3 * m->nt + i];
    tc->inv_t = 1.0 / (tp[VM_T_AF] * tc->nf_t);
    tc->iTS = tc->hs ? 1.0 / tp[VM_T_TS] : 0.0;
    tc->eS = tc->hs ? vm_exp(-p->tau * tc->iTS) : 1.0;
    tc->aS1 = tp[VM_T_AS1];
    tc->aS2 = tp[VM_T_AS2];
    tc->eL = 2.0 * p->tau / tp[VM_T_TL];
    tc->iTL = p->bc ? 1.0 / tp[VM_T_TL] : 0.0;
    tc->fmin = tp[VM_T_FMIN];
    tc->fenv_a = tc->fenv_n = tc->fenv_s = 0.0;
    if (p->fes) {
        tc->fenv_a = p->f_adv / tp[VM_T_F05];
        if (tc->fenv_a < 0.0) tc->fenv_a = 0.0;
        tc->fenv_n = p->f_new / tp[VM_T_F05];
        if (tc->fenv_n < 0.0) tc->fenv_n = 0.0;
        tc->fenv_s = p->f_start / tp[VM_T_F05];
        if (tc->fenv_s < 0.0) tc->fenv_s = 0.0;
    }
}

/* a unit's class in advance_run: at rest, the general case (advance_unit), or
 * the common one, recruited throughout the interval (on) or not (off) */
enum { VM_C_REST, VM_C_OTHER, VM_C_OFF, VM_C_ON };

/* One unit's (f_int, f_eff) over the interval in the general case: a FES
 * unit, a threshold crossing (advance_piece), a branch change within a piece
 * (cascade_m). triseT, tfall: as advance_run finds them (not FES); *om: 1 - Af
 * (for the effective length), updated where Af is re-evaluated. */
static void advance_unit(const vm_model *m, const pass_in *p, const type_consts *tc, int j,
                         double *fi, double *fe, double Su, double leff, double triseT,
                         double tfall, double *om)
{
    const double *tp = tc->tp, thr = m->uthr[j], kk = m->ukk[j];
    const double ua = p->ua, uk = p->uk, ub = p->ub, Lc = p->Lc;
    decay dk = {0.0, 0.0, 1.0};
    if (p->fes) {
        /* the target is U itself; the rise time constant at the frequency
         * (the fall branch's Af is 1 while U > 0 within a piece) */
        double trT = tc->tfr + tc->tf2 * tc->fenv_a, tfT;
        if (p->tau1 > 0.0) {
            tfT = (tp[VM_T_TF3] + ((ua > 0.0 || uk > 0.0) ? tp[VM_T_TF4] : 0.0)) / Lc;
            cascade_m(fi, fe, ua, p->su1, trT, tfT, p->tau1, &dk);
        }
        if (!p->same) dk.T = 0.0;
        tfT = (tp[VM_T_TF3] + ((uk > 0.0 || ub > 0.0) ? tp[VM_T_TF4] : 0.0)) / Lc;
        cascade_m(fi, fe, uk, p->su2, trT, tfT, p->tau2, &dk);
    } else if (thr >= 1.0 || ((ua >= thr) == (uk >= thr) && (uk >= thr) == (ub >= thr))) {
        /* no threshold crossing: advance_piece's cascades directly */
        const int on = thr < 1.0 && uk >= thr;
        const double trs = on ? triseT : tc->tfr;
        if (p->tau1 > 0.0)
            cascade_m(fi, fe, on ? tc->fmin + kk * (ua - thr) : 0.0, on ? kk * p->su1 : 0.0,
                      trs, tfall, p->tau1, &dk);
        if (!p->same) dk.T = 0.0;
        cascade_m(fi, fe, on ? tc->fmin + kk * (uk - thr) : 0.0, on ? kk * p->su2 : 0.0,
                  trs, tfall, p->tau2, &dk);
    } else {
        if (p->tau1 > 0.0)
            advance_piece(p->bc, fi, fe, Su, tc->Ya, leff, ua, uk, p->su1, p->tau1, thr, kk,
                          tc, triseT, tfall, &dk, om);
        if (!p->same) dk.T = 0.0;
        advance_piece(p->bc, fi, fe, Su, tc->Ya, leff, uk, ub, p->su2, p->tau2, thr, kk, tc,
                      triseT, tfall, &dk, om);
    }
}

/* ---- stage 3e: sag, effective length and the argument of each unit's new
 * Af (advance_run's last step over the n units of a run at yu, Au, their
 * (f_int, f_eff) and 1 - Af from a. to d.; hs: the type has sag) ---- */
VM_FORCE_INLINE void run_finish(const pass_in *p, const type_consts *tc, int n, double *yu,
                                double *Au, const double *fi, const double *fe,
                                const double *om, double *ilx, const int bc, const int fes,
                                const int hs)
{
    const double *tp = tc->tp;
    ptrdiff_t r;
    for (r = 0; r < n; r++) {
        double *yk = yu + 4 * r, *Ak = Au + 4 * r;
        const double feff = yk[1], fer = fe[r];
        double S = yk[2], Leff = 1.0, Su, fa;
        yk[0] = fi[r];
        yk[1] = fer;
        /* sag (SPEC 4): the target switches where f_eff (FES: f / f0.5)
         * crosses 0.1, located within the interval (f_eff, f linear in it) */
        if (hs) {
            const double fa0 = fes ? tc->fenv_s : feff, fa1 = fes ? tc->fenv_n : fer;
            /* (FES switches above 0.1, the natural strategies at 0.1: as vm_rhs) */
            int on = fes ? fa0 > VM_SAG_SWITCH : fa0 >= VM_SAG_SWITCH;
            int on1 = fes ? fa1 > VM_SAG_SWITCH : fa1 >= VM_SAG_SWITCH;
            double aSx = on ? tc->aS2 : tc->aS1;
            if (on != on1) {
                double ts = p->tau * (VM_SAG_SWITCH - fa0) / (fa1 - fa0);
                S = aSx + (S - aSx) * vm_exp(-ts * tc->iTS);
                aSx = on ? tc->aS1 : tc->aS2;
                S = aSx + (S - aSx) * vm_exp(-(p->tau - ts) * tc->iTS);
            } else {
                S = aSx + (S - aSx) * tc->eS;
            }
            yk[2] = S;
        }
        /* effective length (Brown & Cheng): Leff' = (L - Leff)^3/(TL (1 - Af)),
         * exact for frozen L and Af */
        if (bc) {
            double e = p->L - yk[3], omr = om[r] > VM_U_OFF ? om[r] : VM_U_OFF;
            /* L - e / sqrt(1 + e^2 eL/(1 - Af)), one division */
            Leff = p->L - e * sqrt(omr / (omr + e * e * tc->eL));
            yk[3] = Leff;
        }
        /* the argument of the new state's Af (Af itself in af_pass) */
        Su = hs ? S : 1.0;
        fa = fes ? tc->fenv_n : fer;
        if (fa <= 0.0 || Su <= 0.0 || tc->Yn <= 0.0) {
            Ak[0] = 0.0;     /* Af = 0 and all its derivatives vanish */
            if (bc) ilx[r] = 0.0;
            continue;
        }
        if (bc) {
            /* nf at Leff (as vm_type_nf, from 1/Leff); *ilx: 1/Leff where nf
             * follows Leff (not clamped, not floored; else 0), for rates_run */
            const double Lx = Leff > VM_LCLAMP_LO ? Leff : VM_LCLAMP_LO, iL = 1.0 / Lx;
            double nfu = vm_nf_law(tp, iL);
            ilx[r] = Leff > VM_LCLAMP_LO ? iL : 0.0;
            if (nfu < VM_NF_MIN) { nfu = VM_NF_MIN; ilx[r] = 0.0; }
            Ak[0] = tc->Yn * Su * fa / (tp[VM_T_AF] * nfu);
            Ak[1] = nfu;
        } else {
            Ak[0] = tc->Yn * Su * fa * tc->inv_t;
            Ak[1] = tc->nf_t;
        }
    }
}

/* ---- stage 3: the n units j0.. (one fiber type) over the interval (SPEC 4
 * "rise and fall", sag, effective length) and the argument of each one's new
 * Af. In steps over all n units, so that the units' divisions and
 * exponentials overlap: the common unit stays on one branch of the cascade
 * and needs one exp(-tau/T) (two when the two half steps differ by more than
 * VM_TAU_NEAR); the others go through advance_unit ---- */
VM_FORCE_INLINE void advance_run(const vm_model *m, const pass_in *p, const type_consts *tc,
                           int j0, int n, double *y, double *A, double *ilx, const int bc,
                           const int fes)
{
    const int nt = m->nt;
    /* the run's unit states and cache entries (pointers, and ptrdiff_t
     * indices: int offsets were sign-extended at every access) */
    double *const yu = y + (3 + nt + 4 * (ptrdiff_t)j0);
    double *const Au = A + (VM_UNIT_OFF * nt + 4 * (ptrdiff_t)j0);
    const double *uthr = m->uthr + j0, *ukk = m->ukk + j0, *tp = tc->tp;
    const double ua = p->ua, uk = p->uk, ub = p->ub, tau1 = p->tau1, tau2 = p->tau2;
    const int two = tau1 > 0.0;
    /* the activation's range over the interval: a unit with thr <= umin is
     * recruited throughout, one with thr > umax never, the others cross their
     * threshold within the interval (two comparisons instead of three pairs) */
    const double umin = ua < uk ? (ua < ub ? ua : ub) : (uk < ub ? uk : ub);
    const double umax = ua > uk ? (ua > ub ? ua : ub) : (uk > ub ? uk : ub);
    /* tau2 within a relative VM_TAU_NEAR of tau1 (the steps of one interval,
     * input times a few ulps off a regular grid): the second piece's
     * exponent x2 = x1 (1 + rel) and decay exp(-x2) = exp(-x1) exp(-x1 rel)
     * from the first's, |x1 rel| <= 1e-6 */
    const int near = two && fabs(tau2 - tau1) <= VM_TAU_NEAR * tau1;
    const int same = two && tau2 == tau1;     /* (then rel = 0: x2 = x1, exp(-x2) = exp(-x1)) */
    const double rel = near ? (tau2 - tau1) / tau1 : 0.0;
    double fi[VM_RUN], fe[VM_RUN], om[VM_RUN], afs[VM_RUN], T[VM_RUN];
    double x1[VM_RUN], x2[VM_RUN], a1[VM_RUN], a2[VM_RUN];
    int cls[VM_RUN], nother = 0;     /* (the number of VM_C_OTHER) */
    ptrdiff_t r;
    /* a. the class of each unit; for the common one its time constants, the
     * branch it starts on and the decay exponents tau/T */
    for (r = 0; r < n; r++) {
        const double *yk = yu + 4 * r, *Ak = Au + 4 * r;
        const double fint = yk[0], feff = yk[1], thr = uthr[r];
        double af, Tt;
        int on;
        fi[r] = fint;
        fe[r] = feff;
        if (fes) {
            om[r] = 1.0;
            afs[r] = 0.0;
            cls[r] = VM_C_OTHER;
            nother++;
            continue;
        }
        if ((thr >= 1.0 || umax < thr) && fint == 0.0 && feff == 0.0) {
            /* at rest and not recruited over the interval: stays 0 */
            fi[r] = 0.0;
            fe[r] = 0.0;
            om[r] = 1.0;
            cls[r] = VM_C_REST;
            continue;
        }
        if (p->use_cache) {
            /* Af from the cache: linear in time and in L */
            double rate = Ak[3] * p->tx;
            af = Ak[0] + rate;
            om[r] = Ak[1] - rate;
            if (!bc) af += Ak[2] * p->dl;
        } else {
            af = unit_af(bc, feff, tc->hs ? yk[2] : 1.0, tc->Ya, bc ? yk[3] : 1.0, tp,
                         tc->nf_t, tc->inv_t, &om[r]);
        }
        afs[r] = af;
        if (thr < 1.0 && umin < thr && thr <= umax) {
            cls[r] = VM_C_OTHER;     /* a threshold crossing */
            nother++;
            continue;
        }
        /* the time constant of the branch it starts on: rise (frozen over the
         * interval, at its middle) or fall */
        on = uk >= thr && thr < 1.0;
        if (fint - feff >= 0.0)
            Tt = rise_T(tc, ukk[r], uk, thr);
        else
            Tt = tc->tf3 + tc->tf4 * af;
        if (Tt < VM_TF_MIN) Tt = VM_TF_MIN;
        T[r] = Tt;
        x1[r] = tau1 / Tt;
        if (!near) x2[r] = tau2 / Tt;     /* (else from x1 in b.) */
        cls[r] = on ? VM_C_ON : VM_C_OFF;
    }
    /* b. the decays exp(-tau/T) (none for FES: its units all go through d.),
     * one loop for each case of the two pieces' lengths */
    if (fes) {
        /* (none) */
    } else if (same) {
        for (r = 0; r < n; r++) {
            if (cls[r] < VM_C_OFF) continue;
            a1[r] = vm_exp(-x1[r]);
            a2[r] = a1[r];
            x2[r] = x1[r];
        }
    } else if (near) {
        for (r = 0; r < n; r++) {
            double d;
            if (cls[r] < VM_C_OFF) continue;
            a1[r] = vm_exp(-x1[r]);
            d = x1[r] * rel;
            x2[r] = x1[r] + d;
            a2[r] = d == 0.0 ? a1[r] : a1[r] * (1.0 - d * (1.0 - 0.5 * d));
        }
    } else {
        for (r = 0; r < n; r++) {
            if (cls[r] < VM_C_OFF) continue;
            a1[r] = two ? vm_exp(-x1[r]) : 1.0;
            a2[r] = vm_exp(-x2[r]);
        }
    }
    /* c. the cascades on the branch the unit starts on (the envelope target
     * linear in time in each piece); a unit whose f_int - f_eff changes sign
     * within a piece is left to d. */
    for (r = 0; !fes && r < n; r++) {
        const double thr = uthr[r], kk = ukk[r];
        double fir = fi[r], fer = fe[r];
        int rise, on;
        if (cls[r] < VM_C_OFF) continue;
        rise = fir - fer >= 0.0;
        on = cls[r] == VM_C_ON;
        if (two) {
            if (on)
                cascade_a(&fir, &fer, tc->fmin + kk * (ua - thr), kk * p->su1, T[r], tau1,
                          x1[r], a1[r]);
            else
                cascade_decay(&fir, &fer, x1[r], a1[r]);
            if ((fir - fer >= 0.0) != rise) { cls[r] = VM_C_OTHER; nother++; continue; }
        }
        if (on)
            cascade_a(&fir, &fer, tc->fmin + kk * (uk - thr), kk * p->su2, T[r], tau2, x2[r],
                      a2[r]);
        else
            cascade_decay(&fir, &fer, x2[r], a2[r]);
        if ((fir - fer >= 0.0) != rise) { cls[r] = VM_C_OTHER; nother++; continue; }
        fi[r] = fir;
        fe[r] = fer;
    }
    /* d. the others, from the state at the start */
    for (r = 0; nother > 0 && r < n; r++) {
        const double *yk = yu + 4 * r;
        const double thr = uthr[r];
        double trs;
        if (cls[r] != VM_C_OTHER) continue;
        /* the rise time constant frozen over the interval, at its middle (the
         * fall one from Af; FES: advance_unit's own) */
        trs = fes ? 0.0 : rise_T(tc, ukk[r], uk, thr);
        advance_unit(m, p, tc, j0 + (int)r, &fi[r], &fe[r], tc->hs ? yk[2] : 1.0,
                     bc ? yk[3] : 1.0, trs, fes ? 0.0 : tc->tf3 + tc->tf4 * afs[r], &om[r]);
    }
    /* e. sag, effective length, the argument of the new Af (one copy for a
     * type with sag and one for a type without) */
    if (tc->hs) run_finish(p, tc, n, yu, Au, fi, fe, om, ilx, bc, fes, 1);
    else run_finish(p, tc, n, yu, Au, fi, fe, om, ilx, bc, fes, 0);
}

/* ---- stage 5: at the new state, the rates of the n units j0.. (one fiber
 * type, SPEC 4), the next cache's dAf/dL, dAf/dt (A[ku + 2], A[ku + 3]) and
 * the type's force coefficients, sums over its units (SPEC 4 "CE force"; see
 * units_pass) ---- */
VM_FORCE_INLINE void rates_run(const vm_model *m, const pass_in *p, const type_consts *tc, int j0,
                         int n, const double *y, double *A, double *dA, double *C, double *dC,
                         const double *ilx, const int bc, const int fes, const int nc,
                         const int hs, const int hy)
{
    const int nt = m->nt, i = m->ut[j0];
    const double *const yu = y + (3 + nt + 4 * (ptrdiff_t)j0);
    double *const Au = A + (VM_UNIT_OFF * nt + 4 * (ptrdiff_t)j0);
    const double *uthr = m->uthr + j0, *ukk = m->ukk + j0, *up = m->up + j0;
    const double ub = p->ub, dYn = tc->dY / tc->Yn, dnf_t = tc->dnf_t, iTS = tc->iTS;
    const double nf1 = tc->tp[VM_T_NF1];
    const double Ueff = p->Ueff, D = p->D, dD = p->dD, dUe = p->dUe;
    const double Tfes = fes ? (tc->tp[VM_T_TF3] + tc->tp[VM_T_TF4] * p->uon_n) / p->Lc : 0.0;
    /* the sums in locals (added to in A, each unit would wait on the store of
     * the one before) */
    double sA = A[i], sdA = dA[i], sAt = A[nt + i], sC = C[i], sdC = dC[i], sCt = C[nt + i];
    ptrdiff_t r;
    for (r = 0; r < n; r++) {
        const double *yk = yu + 4 * r;
        double *Ak = Au + 4 * r;
        double qn = Ak[2], af, om, dq, aL, fint, feff, S, thr, Tf, dfe, dsy, daf, pj;
        if (qn == 0.0) continue;    /* no Af */
        af = Ak[0];
        om = Ak[1];
        dq = om * qn;
        aL = bc ? 0.0 : om * Ak[3] * dnf_t;
        fint = yk[0];
        feff = yk[1];
        S = yk[2];
        thr = uthr[r];
        if (fint - feff >= 0.0) {
            if (fes) Tf = tc->tfr + tc->tf2 * tc->fenv_n;
            else Tf = rise_T(tc, ukk[r], ub, thr);
        } else if (fes) {
            Tf = Tfes;
        } else {
            Tf = tc->tf3 + tc->tf4 * af;
        }
        if (Tf < VM_TF_MIN) Tf = VM_TF_MIN;
        /* dAf/dt through S and Y (dAf/dS = dq/S, dAf/dY = dq/Y) and, but for
         * FES (Af from f), f_eff: dq/f_eff df_eff/dt, df_eff/dt = (f_int - f_eff)/Tf */
        dsy = 0.0;
        dfe = 0.0;
        if (fes) {
            if (hs) dsy = dq / S * (tc->fenv_n > VM_SAG_SWITCH ? tc->aS2 - S : tc->aS1 - S) * iTS;
            if (hy) dsy += dq * dYn;
            dfe = (fint - feff) / Tf;
            daf = dsy;
        } else {
            /* dq ((f_int - f_eff)/(f_eff Tf) + (aSx - S)/(S TS)) in one division */
            double num = fint - feff, den = feff * Tf;
            if (hs) {
                double aSx = feff >= VM_SAG_SWITCH ? tc->aS2 : tc->aS1;
                num = num * S + (aSx - S) * iTS * den;
                den *= S;
            }
            daf = dq * num / den;
            if (hy) daf += dq * dYn;
        }
        if (bc) {
            /* Brown & Cheng: Af through nf at the unit's effective length,
             * dAf/dnf = (1 - Af) x^nf (ln x - 1), Leff' = (L - Leff)^3/(TL (1 - Af)),
             * dnf/dLeff = -nf1/Leff^2 where nf follows Leff (ilx: advance_run);
             * (1 - Af) / max(1 - Af, VM_U_OFF) = 1 but within 1e-300 of Af = 1 */
            const double iL = ilx[r], e = p->L - yk[3];
            if (iL != 0.0)
                daf -= Ak[3] * (nf1 * iL * iL) * e * e * e * tc->iTL
                       * (om > VM_U_OFF ? 1.0 : om / VM_U_OFF);
        } else if (fes && p->f_rate != 0.0) {
            /* FES: Af through f / f0.5 (x linear in it): dAf/df = (1 - Af) nf x^nf / f */
            double daf_f = dq * p->f_rate / p->f_new;
            daf += daf_f;
            dsy += daf_f;
        }
        Ak[2] = aL;
        Ak[3] = daf;
        if (nc && Ueff < thr) continue;
        pj = up[r];
        if (fes) {
            sA += feff * pj * af;
            sdA += feff * pj * aL;
            sC += pj * af;
            sdC += pj * aL;
            sAt += pj * (dfe * af + feff * dsy);
            sCt += pj * dsy;
        } else if (nc) {
            double w = Ueff * (Ueff - thr) / D;
            double dw = ((Ueff - thr) / D + Ueff * (1.0 / D - (Ueff - thr) * dD / (D * D))) * dUe;
            sA += w * af;
            sdA += w * aL;
            sAt += w * daf + dw * af;
        } else {
            sA += af * pj;
            if (!bc) sdA += aL * pj;     /* (Brown & Cheng: aL = 0) */
            sAt += daf * pj;
        }
    }
    A[i] = sA;
    dA[i] = sdA;
    A[nt + i] = sAt;
    C[i] = sC;
    dC[i] = sdC;
    C[nt + i] = sCt;
}

/* the runs of consecutive units of one fiber type (at most VM_RUN), each
 * through 1. its filters over the interval and the argument of its new Af,
 * 2. the new Af, 3. the rates, the next cache and the sums. Inline with the
 * strategy's flags constant: each strategy gets a copy without the others'
 * branches */
VM_FORCE_INLINE void units_runs(const vm_model *m, const pass_in *p, double *y, double *A,
                          double *dA, double *C, double *dC, const int bc, const int fes,
                          const int nc)
{
    const int off = VM_UNIT_OFF * m->nt, *ut = m->ut, *run = m->run;
    int k;
    for (k = 0; k < m->nrun; k++) {
        type_consts tr;
        double ilx[VM_RUN];     /* Brown & Cheng: 1/Leff (advance_run -> rates_run) */
        const int j = run[k], j1 = run[k + 1];
        type_setup(m, ut[j], p, A, &tr);
        advance_run(m, p, &tr, j, j1 - j, y, A, ilx, bc, fes);
        af_pass(A + off + 4 * j, j1 - j);
        /* (one copy for each combination of the type's sag and yield) */
        if (tr.hs) {
            if (tr.hy) rates_run(m, p, &tr, j, j1 - j, y, A, dA, C, dC, ilx, bc, fes, nc, 1, 1);
            else rates_run(m, p, &tr, j, j1 - j, y, A, dA, C, dC, ilx, bc, fes, nc, 1, 0);
        } else {
            if (tr.hy) rates_run(m, p, &tr, j, j1 - j, y, A, dA, C, dC, ilx, bc, fes, nc, 0, 1);
            else rates_run(m, p, &tr, j, j1 - j, y, A, dA, C, dC, ilx, bc, fes, nc, 0, 0);
        }
    }
}

/* ---- the unit side of one step (one pass over the units: stages 1, 2,
 * then 3, 4, 5 for each run of consecutive units of one fiber type) ----
 * 1. Advance Y, Ueff and every unit's filters over tau = tau1 + tau2 with
 *    (L, V) frozen, the activation linear ua -> uk over tau1 (up to the
 *    sample between two steps), then uk -> ub over tau2, time constants
 *    frozen. Af for the fall branch and the effective length: from the
 *    cache (computed tx s before the middle of this interval, at fascicle
 *    length Lref; linear in time and in L) if use_cache, else from the state.
 * 2. At the new state (activation ub, frequency f_new) the per fiber type
 *    coefficients of the CE force for the (L, V) solve, with their rates:
 *    discrete / continuous: Fce = Fpe1 + sum_i a_i (Fpe2 + FLFV_i);
 *    FES: Fce = sum_i a_i FLFV_i + max(0, Fpe1 + Fpe2 sum_i c_i);
 *    a_i = A[i] + dA[i] (L - L_now) + A[nt + i] t, c_i likewise (C, dC);
 *    and each unit's Af, 1 - Af, dAf/dL, dAf/dt as the next cache. */
static void units_pass(const vm_model *m, double tau1, double tau2, double L, double V,
                       double ua, double uk, double ub, double f_adv, double f_new,
                       double f_rate, double f_start, double *y, double *A, double *dA,
                       double *C, double *dC, int use_cache, double Lref, double tx)
{
    const int strat = m->strat, nt = m->nt, nu = m->nu;
    const int nc = strat == VM_S_NC;
    const double tau = tau1 + tau2;
    double dLc, Lc;
    int i;
    pass_in p;

    Lc = vm_clampL(L, &dLc);
    for (i = 0; i < nt; i++) {
        /* the sums of each type, zeroed in one loop (as four of 2 nt, gcc made
         * them four calls of memset) */
        A[i] = 0.0; A[nt + i] = 0.0; dA[i] = 0.0; dA[nt + i] = 0.0;
        C[i] = 0.0; C[nt + i] = 0.0; dC[i] = 0.0; dC[nt + i] = 0.0;
    }
    fl_update(m, L, Lc, dLc, A);
    yield_prepare(m, V, tau1, tau2, y, A);
    p.bc = strat == VM_S_BC;
    p.fes = strat == VM_S_FES;
    p.nc = nc;
    p.use_cache = use_cache;
    p.same = tau1 == tau2;
    p.tau1 = tau1;
    p.tau2 = tau2;
    p.tau = tau;
    p.ua = ua;
    p.uk = uk;
    p.ub = ub;
    p.su1 = tau1 > 0.0 ? (uk - ua) / tau1 : 0.0;
    p.su2 = (ub - uk) / tau2;
    p.L = L;
    p.Lc = Lc;
    p.dLc = dLc;
    p.dl = L - Lref;
    p.tx = tx;
    p.f_adv = f_adv;
    p.f_new = f_new;
    p.f_rate = f_rate;
    p.f_start = f_start;
    p.uon_n = ub > 0.0 ? 1.0 : 0.0;
    p.Ueff = 0.0;
    p.D = 1.0;
    p.dD = 0.0;
    p.dUe = 0.0;
    /* Natural Continuous: Ueff' = (U - Ueff)/T_U exactly over the two pieces */
    if (nc) {
        double Ueff = y[2], TU;
        if (tau1 > 0.0) Ueff = ueff_advance(Ueff, ua, uk, tau1);
        Ueff = ueff_advance(Ueff, uk, ub, tau2);
        y[2] = Ueff;
        p.Ueff = Ueff;
        p.D = vm_nc_denominator(Ueff, m->uthr, nu, &p.dD);
        TU = ub >= Ueff ? VM_TU_RISE : VM_TU_FALL;
        p.dUe = (ub - Ueff) / TU;
    }
    switch (strat) {
    case VM_S_BC: units_runs(m, &p, y, A, dA, C, dC, 1, 0, 0); break;
    case VM_S_FES: units_runs(m, &p, y, A, dA, C, dC, 0, 1, 0); break;
    case VM_S_NC: units_runs(m, &p, y, A, dA, C, dC, 0, 0, 1); break;
    default: units_runs(m, &p, y, A, dA, C, dC, 0, 0, 0); break;
    }
}

/* ---- the curves of the (L, V) solve, evaluated at every Newton iteration:
 * the expressions of vm_tendon, vm_pe1 and vm_fv (vm_internal.h; the
 * reference right-hand side keeps those) with the muscle's quotients taken
 * once (vm_lv_quot), the kernel's exp, one division per curve ---- */

/* log(1 + e^x) and 1 / (1 + e^-x) from one exponential (vm_softplus_sigmoid);
 * log1p(e) by its series of degree 6 for e < VM_LOG1P_SERIES */
VM_INLINE void lv_softplus_sigmoid(double x, double *sp, double *sg)
{
    double e, l, ie;
    if (x < -VM_EXP_MAX) { *sp = 0.0; *sg = 0.0; return; }
    e = vm_exp(-fabs(x));
    if (e < VM_LOG1P_SERIES) {
        /* e - e^2/2 + e^3/3 - e^4/4 + e^5/5 - e^6/6 */
        double e2 = e * e;
        l = e - e2 * ((0.5 - e * (1.0 / 3.0)) + e2 * (0.25 - e * 0.2 + e2 * (1.0 / 6.0)));
    } else {
        l = log1p(e);
    }
    ie = 1.0 / (1.0 + e);
    if (x >= 0.0) { *sp = x + l; *sg = ie; }
    else { *sp = l; *sg = e * ie; }
}

/* Tendon (SE, as vm_tendon): Fse = cT kT ln(exp((Lse - LrT)/kT) + 1),
 * Lse = (Lmt - L0 L)/L0T; *d = dFse/dL */
VM_INLINE double lv_tendon(const vm_model *m, double lmt, double L, double *d)
{
    const double *G = m->G;
    double x = ((lmt - G[VM_G_L0] * L) * m->q.iL0T - G[VM_G_LRT]) * m->q.ikT, sp, sg;
    lv_softplus_sigmoid(x, &sp, &sg);
    *d = m->q.dT * sg;
    return m->q.cTkT * sp;
}

/* PE1 (as vm_pe1): Fpe1 = c1 k1 ln(exp((L/Lmax - Lr1)/k1) + 1) + eta V;
 * *d = dFpe1/dL */
VM_INLINE double lv_pe1(const vm_model *m, double L, double V, double *d)
{
    const double *G = m->G;
    double x = (L * m->q.iLmax - G[VM_G_LR1]) * m->q.ik1, sp, sg;
    lv_softplus_sigmoid(x, &sp, &sg);
    *d = m->q.c1L * sg;
    return m->q.c1k1 * sp + G[VM_G_ETA] * V;
}

/* FV (as vm_fv): (Vmax - V)/(Vmax + (cV0 + cV1 L) V) for V <= 0,
 * (bV - (aV0 + aV1 L + aV2 L^2) V)/(bV + V) for V > 0; derivatives in L, V */
VM_INLINE double lv_fv(const double *tp, double Lc, double dLc, double V, double *dL,
                       double *dV)
{
    double vmax = tp[VM_T_VMAX];
    if (V <= 0.0) {
        double c = tp[VM_T_CV0] + tp[VM_T_CV1] * Lc;
        double den = vmax + c * V;
        double lim = -VM_FV_DEN_MIN * fabs(vmax), id, f;
        if (den > lim) {
            id = 1.0 / lim;
            *dL = 0.0;
            *dV = -id;
            return (vmax - V) * id;
        }
        id = 1.0 / den;
        f = (vmax - V) * id;
        *dL = -f * tp[VM_T_CV1] * V * id * dLc;
        *dV = -(1.0 + f * c) * id;
        return f;
    } else {
        double bv = tp[VM_T_BV];
        double a = tp[VM_T_AV0] + tp[VM_T_AV1] * Lc + tp[VM_T_AV2] * Lc * Lc;
        double id = 1.0 / (bv + V), f = (bv - a * V) * id;
        *dL = -(tp[VM_T_AV1] + 2.0 * tp[VM_T_AV2] * Lc) * V * id * dLc;
        *dV = -(a + f) * id;
        return f;
    }
}

/* CE force (SPEC 4 "CE force", clipped at >= 0) and its derivatives in
 * (L, V), the unit aggregates frozen (linear in L - Lref and in time tau) */
VM_INLINE double lv_force(const vm_model *m, double L, double V, double Lref, double tau,
                          const double *A, const double *dA, const double *C,
                          const double *dC, int fes, double *fL, double *fV)
{
    const double *G = m->G;
    const int nt = m->nt;
    /* the rates and FL entries of each type (pointers: int offsets were
     * sign-extended at every access) */
    const double *const At = A + nt, *const Ct = C + nt;
    const double *const Fl = A + (VM_UNIT_OFF * (ptrdiff_t)nt + 4 * (ptrdiff_t)m->nu);
    double dLc, Lc = vm_clampL(L, &dLc), dfp1, fp1 = lv_pe1(m, L, V, &dfp1);
    double dfp2, fp2 = vm_pe2(G, L, &dfp2), dl = L - Lref, f, gL_, gV_;
    ptrdiff_t i;
    if (!fes) {
        f = fp1; gL_ = dfp1; gV_ = G[VM_G_ETA];
        for (i = 0; i < nt; i++) {
            double a = A[i] + dA[i] * dl + At[i] * tau, dfl, fl, fv, fvL, fvV, g;
            if (a == 0.0 && dA[i] == 0.0) continue;
            dfl = Fl[2 * i + 1];
            fl = Fl[2 * i] + dfl * dl;
            fv = lv_fv(m->TP + i * VM_NTP, Lc, dLc, V, &fvL, &fvV);
            g = fl * fv;
            /* a < 0 (the linear extrapolation of an Af near 0) times a
             * compressive fp2 + g < 0 would pull: none. (At short lengths fp2
             * can reach -1e300: a tiny negative a then gave a huge force and
             * Newton diverged to non-finite values.) */
            if (a < 0.0 && fp2 + g < 0.0) continue;
            f += a * (fp2 + g);
            gL_ += dA[i] * (fp2 + g) + a * (dfp2 + (dfl * fv + fl * fvL));
            gV_ += a * (fl * fvV);
        }
    } else {
        double csum = 0.0, dcsum = 0.0, b;
        f = 0.0; gL_ = 0.0; gV_ = 0.0;
        for (i = 0; i < nt; i++) {
            double a = A[i] + dA[i] * dl + At[i] * tau, dfl, fl, fv, fvL, fvV, g;
            csum += C[i] + dC[i] * dl + Ct[i] * tau;
            dcsum += dC[i];
            if (a == 0.0 && dA[i] == 0.0) continue;
            dfl = Fl[2 * i + 1];
            fl = Fl[2 * i] + dfl * dl;
            fv = lv_fv(m->TP + i * VM_NTP, Lc, dLc, V, &fvL, &fvV);
            g = fl * fv;
            f += a * g;
            gL_ += dA[i] * g + a * (dfl * fv + fl * fvL);
            gV_ += a * (fl * fvV);
        }
        /* csum < 0 (linearised, all c_i near 0) times fp2 <= 0 would pull:
         * none, as for a < 0 above */
        if (csum < 0.0) { csum = 0.0; dcsum = 0.0; }
        b = fp1 + fp2 * csum;
        if (b > 0.0) {
            f += b;
            gL_ += dfp1 + dfp2 * csum + fp2 * dcsum;
            gV_ += G[VM_G_ETA];
        }
    }
    if (f < 0.0) { *fL = 0.0; *fV = 0.0; return 0.0; }
    *fL = gL_; *fV = gV_;
    return f;
}

/* one SDIRK2 stage: solve L = L0s + kL + h gam V, V = V0s + kV + h gam KM (Fse - Fce)
 * by Newton from (Lg, Vg); returns the stage (L, V), its acceleration and dFse/dL */
static void lv_stage(const vm_model *m, double h, double gam, double L0s, double V0s,
                     double kL, double kV, double t_lmt, double tau, double Lg, double Vg,
                     double Lref, const double *A, const double *dA, const double *C,
                     const double *dC, int fes, double *Lo, double *Vo, double *ao,
                     double *dfo, double *q2o)
{
    const double KM = m->G[VM_G_KM], hg = h * gam;
    double L = Lg, V = Vg, dfse = 0.0, fL = 0.0, fV = 0.0, kq, cq;
    int it;
    for (it = 0; it < VM_NEWTON_MAXIT; it++) {
        double fse = lv_tendon(m, t_lmt, L, &dfse);
        double fce = lv_force(m, L, V, Lref, tau, A, dA, C, dC, fes, &fL, &fV);
        double fv_ = KM * (fse - fce);
        double r1 = L - L0s - kL - hg * V;
        double r2 = V - V0s - kV - hg * fv_;
        double j11 = 1.0, j12 = -hg;
        double j21 = -hg * KM * (dfse - fL);
        double j22 = 1.0 + hg * KM * fV;
        double idet = 1.0 / (j11 * j22 - j12 * j21);
        double dL = (r1 * j22 - j12 * r2) * idet;
        double dV = (j11 * r2 - j21 * r1) * idet;
        if (!(fabs(dL) <= 1e300 && fabs(dV) <= 1e300)) break;  /* an overflowed (NaN,
                                 inf) update is never taken: the results stay finite */
        L -= dL;
        V -= dV;
        if (fabs(dL) < VM_NEWTON_TOL_L * (1.0 + fabs(L))
            && fabs(dV) < VM_NEWTON_TOL_V * (1.0 + fabs(V)))
            break;
    }
    *Lo = L;
    *Vo = V;
    *ao = (V - V0s - kV) / hg;   /* the stage derivative from the stage equation */
    *dfo = dfse;
    /* the (L, V) block's Q factor squared, K / c^2 (stiffness K, damping c,
     * per unit mass), at the last Newton iterate */
    kq = KM * (fL - dfse);
    cq = KM * fV;
    *q2o = kq <= 0.0 ? 0.0 : (cq > 0.0 ? kq / (cq * cq) : HUGE_VAL);
}

/* error estimates of one (L, V) solve (F0) */
typedef struct {
    double len;     /* tendon stiffness (at least kmin) x the embedded L error h |V2 - V1| */
    double vel;     /* the taut tendon's stiffness x VM_LV_HORIZON x the embedded V error
                       h |a2 - a1| (or the first stage's against the start's, see
                       lv_sdirk): what a velocity error becomes once a free flight
                       (tendon slack) ends on the tendon again */
    double sg;      /* the least tendon stiffness seen, as a fraction of cT L0 / L0T */
    double q2;      /* the largest Q factor squared of the (L, V) block seen */
} lv_err;

/* (L, V) over h by nlv SDIRK2 substeps from (*L, *V), *a the acceleration at
 * the start (the first stage's predictor; updated to the end's); *err its
 * error estimates (maxima over the substeps) */
static void lv_sdirk(const vm_model *m, double h, int nlv, double *Lp, double *Vp,
                     double *ap, double lmt0, double lmt1, double Lref, const double *A,
                     const double *dA, const double *C, const double *dC, int fes,
                     const double *Y0, double *Yw, lv_err *err)
{
    const double g = VM_GAMMA, hh = h / nlv, hg = hh * g;
    const double kfull = m->G[VM_G_CT] * m->G[VM_G_L0] / m->G[VM_G_L0T];
    const double ktaut = VM_LV_KREL * kfull;
    const double kmin = ktaut > VM_LV_KMIN ? ktaut : VM_LV_KMIN;
    double Ln = *Lp, Vn = *Vp, an = *ap, el = 0.0, ev = 0.0, kleast = HUGE_VAL, q2 = 0.0;
    int sub;
    yield_start(m, hh, Vn, Y0, Yw);
    for (sub = 0; sub < nlv; sub++) {
        double la = lmt0 + (lmt1 - lmt0) * (sub + g) / nlv;
        double lb = lmt0 + (lmt1 - lmt0) * (sub + 1.0) / nlv;
        double ta = (sub + g) * hh - 0.5 * h;
        double tb = (sub + 1.0) * hh - 0.5 * h;
        double L1, V1, a1, d1, L2, V2, a2, d2, kL, kV, e, f, f0, k, qa, qb;
        lv_stage(m, hh, g, Ln, Vn, 0.0, 0.0, la, ta, Ln + hg * Vn, Vn + hg * an, Lref,
                 A, dA, C, dC, fes, &L1, &V1, &a1, &d1, &qa);
        kL = hh * (1.0 - g) * V1;
        kV = hh * (1.0 - g) * a1;
        lv_stage(m, hh, g, Ln, Vn, kL, kV, lb, tb, Ln + kL + hg * V1, Vn + kV + hg * a1,
                 Lref, A, dA, C, dC, fes, &L2, &V2, &a2, &d2, &qb);
        if (qa > q2) q2 = qa;
        if (qb > q2) q2 = qb;
        k = fabs(d1);
        if (fabs(d2) > k) k = fabs(d2);
        if (fabs(d1) < kleast) kleast = fabs(d1);
        if (fabs(d2) < kleast) kleast = fabs(d2);
        if (kmin > k) k = kmin;
        e = k * hh * fabs(V2 - V1);
        /* the velocity error: the stages' accelerations against each other, and
         * the first's against the start's (scaled to the same fraction of the
         * step): a kink of the force early in the step (the fascicle's force
         * reaching its floor 0 while it coasts on a slack tendon) leaves both
         * stages on one side of it, with equal accelerations */
        f = fabs(a2 - a1);
        f0 = fabs(a1 - an) * VM_A0_SCALE;
        f = ktaut * VM_LV_HORIZON * hh * (f0 > f ? f0 : f);
        if (!(e >= 0.0 && f >= 0.0) || !isfinite(L2) || !isfinite(V2))
            el = ev = HUGE_VAL;    /* Newton diverged (a NaN estimate): substeps */
        else {
            if (e > el) el = e;
            if (f > ev) ev = f;
        }
        yield_along(m, hh, V2, Yw);
        Ln = L2;
        Vn = V2;
        an = a2;
    }
    *Lp = Ln;
    *Vp = Vn;
    *ap = an;
    err->len = el;
    err->vel = ev;
    err->sg = kleast / kfull;
    err->q2 = q2;
}

/* The error that the substeps control and its tolerance: the larger of the
 * L and the V estimates (a velocity error of the fascicle, ringing on a taut
 * tendon or set free at a lift-off, becomes a length error in a flight); in
 * a flight regime (the tendon slack within the step or within the last
 * VM_FLIGHT_HOLD s: a free flight of the fascicle, the impact that ends it,
 * the next flight) against the tighter tolerance of a flight: the error that
 * a flight collects over its many steps becomes force at once when it ends on
 * the taut tendon, and an impact that flings the fascicle off again returns
 * it amplified (VM_LV_TOL_FLIGHT). vw: the velocity part's weight
 * (VM_RING_VW in the ringing regime, see fast_step; else 1) */
VM_INLINE double lv_error(const lv_err *e, int flight, double vw, double *tol)
{
    if (flight || e->sg < VM_SLACK_SG) {
        *tol = VM_LV_TOL_FLIGHT;
    } else {
        /* on a tendon below its full stiffness (near its slack length, which
         * the fascicle may leave: a lift-off) the tolerance shrinks with the
         * stiffness fraction, down to the flight's: the ringing's errors
         * start the flight and land on the full stiffness at its impact (a
         * passive stretch ringing 0.2 s on a tendon of 1.6 % of L0, then a
         * 24 ms flight: 9.75e-4 F0 at the impact, 3.5e-4 now) */
        double t = VM_LV_TOL * (e->sg < 1.0 ? e->sg : 1.0);
        *tol = t > VM_LV_TOL_SLACK ? t : VM_LV_TOL_SLACK;
    }
    return e->vel * vw > e->len ? e->vel * vw : e->len;
}

/* ---- the unit side's error estimate (F0) ----
 * The (L, V) solve takes each fiber type's force coefficient a_i linear in
 * time and in L over a step. Its defect: a_i of this pass against the last
 * pass's a_i + rate dt + dA/dL dL (P: those three per type), times the
 * type's |Fpe2| + |FL FV| at the new (L, V): a force error that grows as
 * the step squared where the coefficients curve (a fresh rise, the fall
 * after a step of U). (By their magnitudes: a fascicle held short by its
 * own compressed passive force has the two cancel, and the coefficients'
 * errors make no force until it moves.) Weighted as the (L, V) estimate's
 * velocity part: the velocity error KM x force x h it makes over a step,
 * times VM_LV_HORIZON and a fifth of the taut stiffness (what it becomes
 * when a flight ends on the tendon). *jump: the signed change of the CE
 * force at the step's start that the defects make (sum over the types, at
 * the start's (L, V); FES: the FL FV part only). */
static double unit_defect(const vm_model *m, double h, double dtm, double dl, const double *P,
                          const double *A, double L, double V, double *jump)
{
    const int nt = m->nt, ofl = VM_UNIT_OFF * nt + 4 * m->nu, fes = m->strat == VM_S_FES;
    const double *G = m->G;
    double dLc, Lc = vm_clampL(L, &dLc), d2, fp2 = fes ? 0.0 : vm_pe2(G, L, &d2), e = 0.0;
    double js = 0.0;
    int i;
    for (i = 0; i < nt; i++) {
        double fvL, fvV, fv = vm_fv(m->TP + i * VM_NTP, Lc, dLc, V, &fvL, &fvV);
        double D = A[i] - (P[i] + P[nt + i] * dtm + P[2 * nt + i] * dl);
        double flfv = A[ofl + 2 * i] * fv, g = fp2 + flfv, x = fabs(D) * (fabs(fp2) + fabs(flfv));
        if (x > e) e = x;
        /* the coefficient's change at the step's start (0.5 h before the
         * middle, where D is taken) */
        js += (D - 0.5 * h * (A[nt + i] - P[nt + i])) * g;
    }
    *jump = js;
    return e * VM_LV_KREL * G[VM_G_CT] * G[VM_G_L0] / G[VM_G_L0T] * VM_LV_HORIZON * G[VM_G_KM] * h;
}

/* One internal step of length h, inputs linear from (lmt0, u0, f0) to
 * (lmt1, u1, f1): the unit filters from the middle of the previous step to
 * the middle of this one (a fresh state: from its start), (L, V) frozen at
 * the start; then (L, V) over the step with the unit aggregates of the
 * middle. Returns the (L, V) error estimate of the step in one piece; *estu:
 * the unit side's (unit_defect; 0 for a fresh state's first step); *slack:
 * whether the tendon was slack in the step (a free flight). P: 3 nt scratch. */
static double fast_step(const vm_model *m, double h, double lmt0, double lmt1, double u0,
                        double u1, double f0, double f1, double *y, double *A, double *dA,
                        double *C, double *dC, double *Yw, double *P, double *plan,
                        double *estu, int *slack)
{
    const int nt = m->nt, odl = (VM_UNIT_OFF + 3) * nt + 4 * m->nu;
    const int staggered = plan[4] >= 0.5;
    const double Lprev = plan[3], dtm = plan[5] + 0.5 * h;
    const double uh = 0.5 * (u0 + u1), fh = 0.5 * (f0 + f1);
    const int fes = m->strat == VM_S_FES;
    double Lref, Ln, Vn, a, a0, est, est1, tol;
    const int flight = plan[8] > 0.0;
    const double vw = plan[13] > 0.0 ? VM_RING_VW : 1.0;
    lv_err err;
    /* the last pass's coefficients, rates and L slopes (the unit-side estimate) */
    memcpy(P, A, sizeof(double) * (size_t)(2 * nt));
    memcpy(P + 2 * nt, A + odl, sizeof(double) * (size_t)nt);
    if (!staggered) {
        units_pass(m, 0.0, 0.5 * h, y[0], y[1], u0, u0, uh, f0 + 0.25 * (f1 - f0), fh,
                   (f1 - f0) / h, f0, y, A, dA, C, dC, 0, y[0], 0.0);
    } else {
        double t1 = plan[5];
        units_pass(m, t1, 0.5 * h, y[0], y[1], plan[6], u0, uh, f0, fh, (f1 - f0) / h,
                   plan[7], y, A, dA, C, dC, 1, plan[3], 0.5 * (t1 + 0.5 * h));
    }
    Lref = y[0];
    a = plan[2];
    *estu = 0.0;
    if (staggered) {
        /* the start's acceleration (the first stage's predictor, and what the
         * velocity estimate compares the first stage with) came from the last
         * step's force coefficients: moved by the change of those at the
         * start (their update is not a kink of the force) */
        double jump;
        *estu = unit_defect(m, h, dtm, Lref - Lprev, P, A, y[0], y[1], &jump);
        /* (not where the change is too large for a linear correction: a
         * very short fascicle's Fpe2 reaches -1e300, far outside SPEC 1.5's
         * envelope, and a corrected predictor sent Newton to its limits at
         * every step: 28 times the time) */
        if (fabs(jump) < VM_A0_JUMP_MAX) a -= m->G[VM_G_KM] * jump;
    }
    memcpy(A + odl, dA, sizeof(double) * (size_t)nt);
    plan[3] = Lref;
    plan[4] = 1.0;
    plan[5] = 0.5 * h;
    plan[6] = uh;
    plan[7] = fh;
    a0 = a;
    Ln = y[0]; Vn = y[1];
    lv_sdirk(m, h, 1, &Ln, &Vn, &a, lmt0, lmt1, Lref, A, dA, C, dC, fes, y + 3, Yw, &err);
    est = lv_error(&err, flight, vw, &tol);
    est1 = err.len;
    /* the ringing regime: a stiff, barely damped (L, V) block (a relaxed
     * fascicle on a stiff tendon: Q 5-60 on one of 1-2 % of L0, at most 0.85
     * for the Appendix E muscle) in motion. A ringing that little damps
     * keeps its phase error until a fling throws the fascicle off the
     * tendon, and then each impact of its rattle amplifies it (U stepped
     * down to 0, then a ramp at 3.7 L0/s: a state error of 6e-7 F0 and
     * 8e-10 L0 before the ramp was 3.1e-3 F0 after ten impacts; finer steps
     * alone or tighter tolerances alone did not converge to the limit).
     * In the regime, for VM_RING_HOLD after its last such step: the velocity
     * estimate weighted VM_RING_VW times more, and every internal step
     * VM_RING_F times shorter (plan_interval): 2.8e-4 F0 there */
    if (err.q2 > VM_RING_Q * VM_RING_Q
        && (err.vel * VM_RING_VW > tol || err.len > tol))
        plan[13] = VM_RING_HOLD;
    else if (plan[13] > 0.0) plan[13] = plan[13] > h ? plan[13] - h : 0.0;
    {
        /* substeps while the estimate (of the substeps themselves: the stiffness
         * may change within the step, a slack tendon caught up) exceeds the
         * tolerance; the error of one substep scales as its length squared */
        int nlv = 1;
        while (est > tol && nlv < VM_LV_MAXSUB) {
            double r = ceil(nlv * sqrt(est / tol));
            int nl = r < VM_LV_MAXSUB ? (int)r : VM_LV_MAXSUB;   /* (a NaN: the limit) */
            nlv = nl < 2 * nlv ? 2 * nlv : nl;
            if (nlv > VM_LV_MAXSUB) nlv = VM_LV_MAXSUB;
            Ln = y[0]; Vn = y[1]; a = a0;
            lv_sdirk(m, h, nlv, &Ln, &Vn, &a, lmt0, lmt1, Lref, A, dA, C, dC, fes, y + 3, Yw,
                     &err);
            est = lv_error(&err, flight, vw, &tol);
        }
    }
    /* the flight regime's time left */
    *slack = err.sg < VM_SLACK_SG;
    if (*slack) plan[8] = VM_FLIGHT_HOLD;
    else if (plan[8] > 0.0) plan[8] = plan[8] > h ? plan[8] - h : 0.0;
    if (!(isfinite(Ln) && isfinite(Vn) && isfinite(a))) {
        /* Newton diverged even on the finest substeps (inputs far outside
         * SPEC 1.5's envelope): (L, V) held over this step, so that the
         * results stay finite */
        Ln = y[0];
        Vn = y[1];
        a = 0.0;
        memcpy(Yw, y + 3, sizeof(double) * (size_t)m->nt);
    }
    y[0] = Ln;
    y[1] = Vn;
    memcpy(y + 3, Yw, sizeof(double) * (size_t)m->nt);
    plan[2] = a;
    return est1;
}

/* a refinement window (plan[1], plan[12]) for the next VM_REFINE_T s at a step
 * of at most hmax / factor (an open window keeps the finer of the two) */
static void open_window(double *plan, double factor)
{
    if (plan[1] <= 0.0 || factor > plan[12]) plan[12] = factor;
    if (plan[1] < VM_REFINE_T) plan[1] = VM_REFINE_T;
}

/* Number of internal steps for one input interval: hmax, or finer within a
 * refinement window: hmax / VM_REFINE_F for VM_REFINE_T after a jump of the
 * input velocity or of the activation's slope (a step of U: the units'
 * force changes at once), after an FES frequency switched on or off, after a
 * step with a large (L, V) estimate; the step the unit side's estimate asks
 * for (see vm_fast_advance); hmax / VM_IMPACT_F after an impact in a flight
 * regime, and over a step of U and VM_USTEP_T after it. VM_FRESH_STEPS for
 * a fresh state's first interval; after a window or a fresh state the step
 * grows back by halves. In the ringing regime (plan[13], see fast_step)
 * every step VM_RING_F times shorter. Steps short enough that U
 * changes by at most VM_DU_STEP in each; FES: also that f / f0.5 changes by
 * at most VM_FES_DFENV */
static int plan_interval(const vm_model *m, double dt, double l0, double l1, double u0,
                         double u1, double f0, double f1, double hmax, double *plan)
{
    double sl = (l1 - l0) / dt, su = (u1 - u0) / dt, hk = hmax, rl, r;
    int ns;
    /* a refinement window after a jump of the input velocity, a change of the
     * activation's slope, or (FES) a frequency switched on or off: Af jumps
     * there (it is 0 at f = 0, and nf at its floor at long lengths makes it a
     * step of f) */
    if (fabs(sl - plan[0]) / m->G[VM_G_L0] > VM_KINK_TOL
        || fabs(su - plan[11]) * dt > VM_UKINK_TOL
        || (m->strat == VM_S_FES && (f0 > 0.0) != (f1 > 0.0)))
        open_window(plan, VM_REFINE_F);
    rl = plan[1];
    if (rl > 0.0) {
        hk = hmax / (plan[12] > 1.0 ? plan[12] : 1.0);
        rl -= dt;
        if (rl <= 0.0) plan[12] = 0.0;
    }
    /* a step of U: the unit filters' splitting error there (L, V and the
     * fall time constants frozen over each step while the rates change
     * fastest) is far below any tolerance but a later fling amplifies it
     * (Natural Discrete, U 0.87 -> 0.28 within one 0.5 ms row, a ramp at
     * 3.7 L0/s 51 ms later: 1.9e-3 F0 at the landing at hmax / 8; at
     * hmax / 16, 32, 64, 128 over the step's row and the next 1 ms:
     * 1.3e-3, 8.1e-4, 6.3e-4, 5.9e-4; over the step's row alone 1.8e-3):
     * the impact refinement over this interval and the next VM_USTEP_T (its
     * time left ends half an interval from 0, clear of round-off). Not where
     * U changed nearly as much in the last interval: a noisy U (0.5 + 0.2
     * N(0, 1) at each 1 ms row, Natural Discrete, 0.6 s) took 2.9 times as
     * long as without this refinement when every such row was refined (a
     * force error of 6e-7 F0 instead of 6e-6), 1.5 times now (4e-6) */
    if (fabs(u1 - u0) > VM_USTEP_DU && fabs(u1 - u0) > VM_USTEP_REL * fabs(plan[11]) * dt
        && plan[9] < VM_USTEP_T + 0.5 * dt)
        plan[9] = VM_USTEP_T + 0.5 * dt;
    if (plan[9] > 0.0) {
        hk = hmax / VM_IMPACT_F;
        plan[9] -= dt;
    }
    if (plan[13] > 0.0) hk /= VM_RING_F;
    if (hk < hmax) {
        plan[10] = hmax / hk;
    } else if (plan[10] > 1.0) {
        /* after a refinement window the step grows back by halves, one input
         * interval each (a full step at once, its force coefficients taken
         * linear over the window's fast changes, rang the fascicle on the
         * tendon again or, after an impact, set it coasting 1.6e-3 L0/s too
         * fast: 4.9e-2 F0 at the next impact) */
        plan[10] *= 0.5;
        if (plan[10] > 1.0) hk = hmax / plan[10];
    }
    r = ceil(dt / hk - 1e-9);
    /* at most VM_DU_STEP of activation in each step: recruitment and firing
     * rates follow U, and a steep rise of U that recruits many units within
     * one step leaves their filters off (38 Brown & Cheng units recruited by U
     * 0 -> 0.79 within 0.5 ms in four steps: 2.0e-3 F0 at an impact 27 ms
     * later; in 16 steps 7.6e-5) */
    {
        double ru = ceil(fabs(u1 - u0) / VM_DU_STEP - 1e-9);
        if (ru > r) r = ru;
    }
    if (m->strat == VM_S_FES && f1 != f0) {
        double ifmax = 0.0, rf;
        int i;
        for (i = 0; i < m->nt; i++) {
            double x = 1.0 / m->TP[i * VM_NTP + VM_T_F05];
            if (x > ifmax) ifmax = x;
        }
        rf = ceil(fabs(f1 - f0) * ifmax / VM_FES_DFENV - 1e-9);
        if (rf > r) r = rf;
    }
    /* a fresh state (unit filters synchronous with L, V): its first step
     * advances the units over half a step with (L, V) frozen at the start,
     * first order, so the first interval is cut shorter */
    if (plan[4] < 0.5 && r < VM_FRESH_STEPS) {
        r = VM_FRESH_STEPS;
        /* and the next ones grow back by halves (a full step right after it:
         * 2.2e-3 F0 for a light fascicle on a stiff tendon, 10 ms later) */
        if (plan[10] < hmax * r / dt) plan[10] = hmax * r / dt;
    }
    ns = r < 1.0 ? 1 : (r < VM_MAX_STEPS ? (int)r : VM_MAX_STEPS);
    plan[0] = sl;
    plan[1] = rl;
    plan[11] = su;
    return ns;
}

double vm_fast_advance(const vm_model *m, double dt, double lmt0, double lmt1,
                       double u0, double u1, double f0, double f1, double *y,
                       double hmax, double *A, double *dA, double *C, double *dC,
                       double *Yw, double *P, double *plan)
{
    int ns = plan_interval(m, dt, lmt0, lmt1, u0, u1, f0, f1, hmax, plan), s, slack;
    double wb = 0.0, span = 1.0, taken = 0.0, d;   /* the steps' span: [wb, 1] of dt */
    for (s = 0; s < ns; s++) {
        double w0, w1, h, est, estu, tolu;
        if (span == 1.0) {
            w0 = (double)s / ns;
            w1 = (double)(s + 1) / ns;
            h = dt / ns;
        } else {
            w0 = wb + span * s / ns;
            w1 = s + 1 == ns ? 1.0 : wb + span * (s + 1) / ns;
            h = (w1 - w0) * dt;
        }
        est = fast_step(m, h, lmt0 + w0 * (lmt1 - lmt0), lmt0 + w1 * (lmt1 - lmt0),
                        u0 + w0 * (u1 - u0), u0 + w1 * (u1 - u0), f0 + w0 * (f1 - f0),
                        f0 + w1 * (f1 - f0), y, A, dA, C, dC, Yw, P, plan, &estu, &slack);
        taken += 1.0;
        /* fast (L, V) dynamics (an impact on a taut tendon, ringing): the next
         * intervals refined as after a velocity jump */
        if (est > VM_EST_REFINE) {
            if (plan[8] > 0.0) plan[9] = VM_REFINE_T;
            else open_window(plan, VM_REFINE_F);
        }
        /* the unit side's estimate against its tolerance (that of the (L, V)
         * solve, tighter in a flight regime). In a free flight (the tendon
         * slack in this step) a force error's velocity error travels with the
         * fascicle for up to VM_FLIGHT_HOLD and lands on the full stiffness
         * at the impact: weighted VM_FLIGHT_UNIT_W times more (a 1.3 kg
         * fascicle coasting 0.1 s between bounces on a tendon of 1 % of L0:
         * 3.7e-3 F0 at the impact before) */
        if (slack) estu *= VM_FLIGHT_UNIT_W;
        tolu = plan[8] > 0.0 ? VM_LV_TOL_SLACK : VM_LV_TOL;
        if (estu > tolu) {
            /* over it: the next intervals at the step that brings it there, at
             * most hmax / VM_IMPACT_F */
            double need = hmax / h * pow(estu / tolu, VM_UNIT_POW);
            open_window(plan, need < VM_IMPACT_F ? need : VM_IMPACT_F);
            /* and the rest of this interval too, at most hmax / VM_REPLAN_F,
             * where that is VM_REPLAN_GAIN times finer than this step: the
             * force changes fastest within an interval that steps an input
             * (an FES frequency 0.3 -> 45 pps within one row: 1.5e-3 F0 at the
             * impact 3 ms later) */
            if (w1 < 1.0 && need * h > VM_REPLAN_GAIN * hmax) {
                double r = ceil((1.0 - w1) * dt * (need < VM_REPLAN_F ? need : VM_REPLAN_F)
                                / hmax - 1e-9);
                if (r > ns - s - 1 && taken + r < VM_MAX_STEPS) {
                    wb = w1;
                    span = 1.0 - w1;
                    ns = (int)r;
                    s = -1;
                }
            }
        }
    }
    return vm_tendon(m->G, lmt1, y[0], &d);
}
