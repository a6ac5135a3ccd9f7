/* Private to the kernel's .c files: the object layouts and the SPEC 4
 * equation pieces shared by the reference right-hand side and the fast
 * scheme. */
#ifndef VM_INTERNAL_H
#define VM_INTERNAL_H

#include <math.h>
#include <string.h>
#include "vm_kernel.h"

#if defined(_MSC_VER)
#define VM_INLINE static __inline
#define VM_FORCE_INLINE static __forceinline
#elif defined(__GNUC__)
#define VM_INLINE static inline
#define VM_FORCE_INLINE static inline __attribute__((always_inline))
#else
#define VM_INLINE static inline
#define VM_FORCE_INLINE static inline
#endif
/* VM_FORCE_INLINE: a large function inlined where it is called with
 * constant flags (one copy per strategy without the others' branches) */

/* ---- numbers of SPEC 3, 4 and of the fast scheme ---- */
#define VM_TU_RISE 0.03      /* s: Natural Continuous Ueff time constant, U >= Ueff (SPEC 3) */
#define VM_TU_FALL 0.15      /* s: ... U < Ueff */
#define VM_SAG_SWITCH 0.1    /* f_eff at which the sag target switches aS1 -> aS2 (SPEC 4) */
#define VM_LCLAMP_LO 0.05    /* L0: the contractile element's curves use L clamped here */
#define VM_LCLAMP_HI 3.0
#define VM_NF_MIN 1e-3       /* nf floor (nf < 0 at long lengths, SPEC 5) */
#define VM_TF_MIN 1e-6       /* s: Tf floor */
#define VM_U_OFF 1e-300      /* 1 - Af floor in the effective-length law */
#define VM_EXP_MAX 700.0     /* exponent cap (overflow) */
#define VM_FV_DEN_MIN 1e-3   /* FV's lengthening denominator kept <= -this * |Vmax| */
#define VM_LOG1P_SERIES 9.765625e-4  /* 2^-10: log1p(e) by its series of degree 6 below this
                                    (truncation below e^7/7: 1.4e-19 relative) */

/* fast scheme */
#define VM_NEWTON_TOL_L 1e-7 /* Newton stop |dL| < tol (1 + |L|) */
#define VM_NEWTON_TOL_V 1e-5 /* ... |dV| < tol (1 + |V|) */
#define VM_NEWTON_MAXIT 30
#define VM_LV_TOL 2e-4       /* F0: (L, V) step error estimate above this -> substeps */
#define VM_LV_MAXSUB 128     /* substep limit (the substeps are redone, more of them,
                                while their own estimate stays above VM_LV_TOL) */
#define VM_LV_TOL_SLACK 2e-5 /* F0: the unit side's tolerance in a flight regime (see
                                VM_SLACK_SG), and the floor of the (L, V) tolerance that
                                shrinks with the tendon's stiffness (lv_error): the error a
                                free flight of the fascicle collects over its many steps,
                                and the velocity error it starts with, become force at
                                once when the flight ends on the taut tendon (an impact) */
#define VM_LV_TOL_FLIGHT 5e-6 /* F0: ... and the (L, V) solve's in the flight regime
                                itself: an impact that flings the fascicle off the tendon
                                again returns the length error it had before as a
                                velocity error of the next flight (a 50 cm fascicle held
                                short on a slack 1 % tendon, then jerked at 3.7 L0/s:
                                8e-9 L0 before the jerk, 1.8e-3 F0 at the landing) */
#define VM_A0_JUMP_MAX 1.0   /* F0: the start's acceleration is corrected for the units
                                pass's change of the CE force up to this change */
#define VM_SLACK_SG 0.01     /* the tendon is slack where its stiffness is below this
                                fraction of the taut stiffness cT L0 / L0T */
#define VM_FLIGHT_HOLD 0.1   /* s: a flight regime lasts this long after the tendon was
                                last seen slack (the impact, the next flight) */
#define VM_LV_HORIZON 1e-2   /* s: the (L, V) estimate also counts the embedded velocity
                                error times this (what it becomes in L over a flight)
                                times VM_LV_KREL's stiffness */
#define VM_IMPACT_F 32.0     /* a step with a large estimate in a flight regime (an
                                impact) refines the next VM_REFINE_T at hmax / this */
#define VM_REPLAN_GAIN 1.5   /* the unit-side estimate re-plans the rest of an input
                                interval at the step it asks for when that is this
                                much finer than the current one ... */
#define VM_REPLAN_F 1024.0   /* ... at most hmax / this */
#define VM_FLING_W 10.0      /* ... and this more: a length error that a free fascicle
                                carries into an impact which throws it off the tendon
                                again (a fling) comes back as a velocity error of the
                                next flight, times its omega T (72 in the survey's case:
                                1.4e-8 L0 before a fling -> 1.5e-3 F0 at the next
                                impact 40 ms later) */
#define VM_FLIGHT_UNIT_W (VM_FLING_W * VM_FLIGHT_HOLD / (VM_LV_KREL * VM_LV_HORIZON))
                             /* the unit-side estimate's weight in a free flight: the
                                velocity error travels a flight's length, not
                                VM_LV_HORIZON, and lands on the full stiffness */
#define VM_DU_STEP 0.05      /* activation: at most this change in one internal step */
#define VM_FRESH_STEPS 8.0   /* a fresh state's first input interval is taken in at
                                least this many steps */
#define VM_EST_REFINE 1e-3   /* F0: a step whose one-piece estimate exceeds this (a slack
                                tendon caught up, an impact) opens a refinement window
                                as a velocity jump does */
#define VM_FES_DFENV 0.05    /* FES: internal steps short enough that f / f0.5 changes by
                                at most this in each (Af follows f unfiltered and is far
                                from linear in it: at 0.25, a step of 80 pps within one
                                row left 2.8e-3 F0 at the impact after it) */
#define VM_LV_KMIN 20.0      /* F0/L0: stiffness floor of the estimate (a slack tendon) */
#define VM_LV_KREL 0.2       /* ... and at least this times the taut tendon's stiffness
                                cT L0 / L0T: a slack tendon's L error becomes force when
                                it is caught up (short tendons, passive stretch) */
#define VM_KINK_TOL 0.05     /* L0/s: an input-velocity change larger than this ... */
#define VM_UKINK_TOL 0.05    /* or an activation-slope change larger than this times the
                                input interval (a step of U of this size in one row) ... */
#define VM_REFINE_T 0.02     /* s: ... is followed by this long ... */
#define VM_REFINE_F 8.0      /* ... at an internal step hmax / this (mass-tendon ringing) */
#define VM_USTEP_DU 0.1     /* an input interval whose activation changes by more than
                               this (a step of U: units recruited or derecruited, rates
                               changing at once) ... */
#define VM_USTEP_REL 4.0    /* ... and by more than this times the last interval's
                               change (a step, not one row of a noisy activation: a
                               noisy U would be refined at every row) ... */
#define VM_USTEP_T 1e-3     /* s: ... and the next this long after it are taken at
                               hmax / VM_IMPACT_F */
#define VM_RING_Q 3.0       /* the ringing regime: where the (L, V) block's Q factor
                               sqrt(K) / c (stiffness K, damping c, per unit mass) is
                               above this (a relaxed fascicle on a stiff tendon) ... */
#define VM_RING_VW 30.0     /* ... and its velocity estimate, weighted this much more,
                               exceeds the tolerance (the block is in motion) ... */
#define VM_RING_HOLD 0.1    /* s: ... for this long after such a step: the velocity
                               estimate weighted VM_RING_VW times more ... */
#define VM_RING_F 6.0       /* ... and every internal step this many times shorter */
#define VM_UNIT_POW (1.0 / 3.0)   /* the unit-side estimate scales as step^(1/this) (its
                                coefficients' defect as step^2, times the step) */
#define VM_FL_REUSE 1e-4     /* L0: FL taken linear while L moves less than this */
#define VM_TAU_NEAR 1e-9     /* the units' second half-step decay from the first when the
                                two lengths differ by at most this (relative) */
#define VM_MAX_STEPS 100000000   /* internal steps per input interval, at most */
#define VM_UNIT_OFF 6        /* cache: per-type blocks before the per-unit entries */
#define VM_RUN 32            /* the units pass advances at most this many units together
                                (consecutive, of one fiber type: a run) */

/* the muscle's quotients that the fast scheme's (L, V) solve takes at every
 * Newton iteration (vm_fast.c: lv_tendon, lv_pe1), computed once per model */
typedef struct {
    double iL0T, ikT, cTkT, dT;     /* tendon: 1/L0T, 1/kT, cT kT, -cT L0/L0T */
    double iLmax, ik1, c1k1, c1L;   /* PE1: 1/Lmax, 1/k1, c1 k1, c1/Lmax */
} vm_lv_quot;

struct vm_model {
    int nt, nu, strat;
    double G[VM_NG];
    vm_lv_quot q;
    double *TP;      /* nt * VM_NTP */
    int *ut;         /* nu */
    double *up;      /* nu */
    double *uthr;    /* nu */
    double *ukk;     /* nu: the envelope's slope in U, (fmax - fmin)/(1 - thr) (0: thr >= 1) */
    int nrun;        /* the fast scheme's runs of consecutive units of one fiber type, */
    int *run;        /* at most VM_RUN each: run k is units run[k] .. run[k + 1] - 1 */
};

struct vm_sim {
    const vm_model *m;
    double hmax;
    double *y;                  /* vm_state_size */
    double plan[VM_PLAN_SIZE];
    double *A;                  /* vm_cache_size: the Af cache */
    double *dA, *C, *dC;        /* 2 nt each: scratch of one step */
    double *Yw;                 /* 3 nt: Y along the (L, V) substeps (yield_start) */
    double *P;                  /* 3 nt: the last pass's force coefficients (unit_defect) */
    double last[3];             /* previous inputs: lmt (cm), u, f */
};

/* fast scheme (vm_fast.c) */
double vm_fast_advance(const vm_model *m, double dt, double lmt0, double lmt1,
                       double u0, double u1, double f0, double f1, double *y,
                       double hmax, double *A, double *dA, double *C, double *dC,
                       double *Yw, double *P, double *plan);

/* ---- the fast scheme's own exp ----
 * exp(x) = 2^(k/64) e^r, k = round(64 x/ln 2), r = x - k ln2/64 (|r| <= ln2/128,
 * ln2/64 in two parts, the first with 36 bits so that k times it is exact),
 * 2^(k/64) = 2^(k div 64) 2^((k mod 64)/64) from a table, e^r - 1 by its
 * Taylor polynomial of degree 5 (truncation below 4e-17). Within 1.4 ulp of
 * the exact value (tests/core/test_kernel_math.py); |x| >= 708 (near under-
 * and overflow), infinities and NaN go to libm's exp. Inline and without
 * libm's call and error handling: about a quarter cheaper than exp in the
 * units pass's loops. The table: float(Decimal(2) ** (Decimal(j) / 64)) with
 * Python's decimal module at 50 digits. */
#define VM_EXP_INVL 92.33248261689366   /* 64 / ln 2 */
#define VM_EXP_LHI 0.010830424696223417   /* ln 2 / 64, high part */
#define VM_EXP_LLO 2.572804622327669e-14   /* ... low part */
#define VM_ROUND_SHIFT 6755399441055744.0   /* 1.5 2^52: (t + this) - this rounds t */

VM_INLINE uint64_t vm_bits(double x) { uint64_t u; memcpy(&u, &x, sizeof u); return u; }
VM_INLINE double vm_double(uint64_t u) { double x; memcpy(&x, &u, sizeof x); return x; }

VM_INLINE double vm_exp(double x)
{
    static const double tab[64] = {     /* 2^(j/64), rounded to nearest */
        1, 1.0108892860517005, 1.0218971486541166, 1.0330248790212284,
        1.0442737824274138, 1.0556451783605572, 1.0671404006768237, 1.0787607977571199,
        1.0905077326652577, 1.1023825833078409, 1.1143867425958924, 1.1265216186082418,
        1.1387886347566916, 1.1511892299529827, 1.1637248587775775, 1.1763969916502812,
        1.189207115002721, 1.2021567314527031, 1.215247359980469, 1.22848053610687,
        1.241857812073484, 1.2553807570246911, 1.2690509571917332, 1.2828700160787783,
        1.2968395546510096, 1.3109612115247644, 1.3252366431597413, 1.3396675240533029,
        1.3542555469368927, 1.3690024229745905, 1.383909881963832, 1.3989796725383112,
        1.4142135623730951, 1.42961333839197, 1.4451808069770467, 1.460917794180647,
        1.4768261459394993, 1.4929077282912648, 1.5091644275934228, 1.5255981507445384,
        1.5422108254079407, 1.5590044002378369, 1.5759808451078865, 1.593142151342267,
        1.6104903319492543, 1.6280274218573478, 1.6457554781539649, 1.6636765803267364,
        1.681792830507429, 1.7001063537185235, 1.7186192981224779, 1.7373338352737062,
        1.7562521603732995, 1.7753764925265212, 1.7947090750031072, 1.8142521755003989,
        1.8340080864093424, 1.8539791250833855, 1.8741676341103, 1.8945759815869656,
        1.9152065613971474, 1.9360617934922943, 1.9571441241754002, 1.9784560263879509
    };
    double t, kd, r, q, s;
    uint64_t k;
    if (!(fabs(x) < 708.0)) return exp(x);
    t = x * VM_EXP_INVL + VM_ROUND_SHIFT;
    kd = t - VM_ROUND_SHIFT;                      /* k */
    k = vm_bits(t) - vm_bits(VM_ROUND_SHIFT);     /* k as an integer (mod 2^64) */
    r = (x - kd * VM_EXP_LHI) - kd * VM_EXP_LLO;
    q = r + (r * r) * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0))));
    /* 2^(k/64): the table entry with k div 64 added to its exponent (k + 2^30
     * keeps the shift on a non-negative number) */
    s = vm_double(vm_bits(tab[k & 63])
                  + ((((k + ((uint64_t)1 << 30)) >> 6) - ((uint64_t)1 << 24)) << 52));
    return s + s * q;
}

/* ---- SPEC 4 pieces ---- */

/* log(1 + e^x) and 1 / (1 + e^-x) from one exponential */
VM_INLINE void vm_softplus_sigmoid(double x, double *sp, double *sg)
{
    double e;
    if (x < -VM_EXP_MAX) { *sp = 0.0; *sg = 0.0; return; }
    e = exp(-fabs(x));
    if (x >= 0.0) { *sp = x + log1p(e); *sg = 1.0 / (1.0 + e); }
    else { *sp = log1p(e); *sg = e / (1.0 + e); }
}

/* Tendon (SE): Fse = cT kT ln(exp((Lse - LrT)/kT) + 1), Lse = (Lmt - L0 L)/L0T;
 * *d = dFse/dL */
VM_INLINE double vm_tendon(const double *G, double lmt, double L, double *d)
{
    double lse = (lmt - G[VM_G_L0] * L) / G[VM_G_L0T];
    double x = (lse - G[VM_G_LRT]) / G[VM_G_KT];
    double sp, sg;
    vm_softplus_sigmoid(x, &sp, &sg);
    *d = -G[VM_G_CT] * sg * G[VM_G_L0] / G[VM_G_L0T];
    return G[VM_G_CT] * G[VM_G_KT] * sp;
}

/* PE1: Fpe1 = c1 k1 ln(exp((L/Lmax - Lr1)/k1) + 1) + eta V; *d = dFpe1/dL */
VM_INLINE double vm_pe1(const double *G, double L, double V, double *d)
{
    double x = (L / G[VM_G_LMAX] - G[VM_G_LR1]) / G[VM_G_K1];
    double sp, sg;
    vm_softplus_sigmoid(x, &sp, &sg);
    *d = G[VM_G_C1] * sg / G[VM_G_LMAX];
    return G[VM_G_C1] * G[VM_G_K1] * sp + G[VM_G_ETA] * V;
}

/* PE2: Fpe2 = min(0, c2 (exp(k2 (L - Lr2)) - 1)); *d = dFpe2/dL */
VM_INLINE double vm_pe2(const double *G, double L, double *d)
{
    double arg = G[VM_G_K2] * (L - G[VM_G_LR2]);
    double c2 = G[VM_G_C2], e, f;
    *d = 0.0;
    if ((c2 <= 0.0 && arg <= 0.0) || (c2 >= 0.0 && arg >= 0.0))
        return 0.0;     /* c2 (e^arg - 1) >= 0: the min(0, ...) is 0 */
    if (arg > VM_EXP_MAX) arg = VM_EXP_MAX;
    e = exp(arg);
    f = c2 * (e - 1.0);
    if (f < 0.0) {
        *d = (arg >= VM_EXP_MAX) ? 0.0 : c2 * G[VM_G_K2] * e;
        return f;
    }
    return 0.0;
}

/* L clamped to [VM_LCLAMP_LO, VM_LCLAMP_HI]; *dLc = dLc/dL */
VM_INLINE double vm_clampL(double L, double *dLc)
{
    if (L < VM_LCLAMP_LO) { *dLc = 0.0; return VM_LCLAMP_LO; }
    if (L > VM_LCLAMP_HI) { *dLc = 0.0; return VM_LCLAMP_HI; }
    *dLc = 1.0;
    return L;
}

/* FL = exp(-|(L^beta - 1)/omega|^rho); *dfl = dFL/dL */
VM_INLINE double vm_fl(const double *tp, double Lc, double dLc, double *dfl)
{
    double beta = tp[VM_T_BETA], om = tp[VM_T_OMEGA], rho = tp[VM_T_RHO];
    double lb = pow(Lc, beta);
    double w = (lb - 1.0) / om;
    double aw = fabs(w);
    if (aw > 0.0) {
        double p = pow(aw, rho);
        double fl = exp(-p);
        *dfl = -fl * rho * p / aw * (w > 0 ? 1.0 : -1.0) * beta * lb / Lc / om * dLc;
        return fl;
    }
    *dfl = 0.0;
    return 1.0;
}

/* FV: (Vmax - V)/(Vmax + (cV0 + cV1 L) V) for V <= 0,
 * (bV - (aV0 + aV1 L + aV2 L^2) V)/(bV + V) for V > 0; derivatives in L, V */
VM_INLINE double vm_fv(const double *tp, double Lc, double dLc, double V,
                       double *dL, double *dV)
{
    double vmax = tp[VM_T_VMAX];
    if (V <= 0.0) {
        double c = tp[VM_T_CV0] + tp[VM_T_CV1] * Lc;
        double den = vmax + c * V;
        double lim = -VM_FV_DEN_MIN * fabs(vmax);
        if (den > lim) {
            den = lim;
            *dL = 0.0;
            *dV = -1.0 / den;
            return (vmax - V) / den;
        }
        *dL = -(vmax - V) * tp[VM_T_CV1] * V / (den * den) * dLc;
        *dV = (-den - (vmax - V) * c) / (den * den);
        return (vmax - V) / den;
    } else {
        double bv = tp[VM_T_BV];
        double a = tp[VM_T_AV0] + tp[VM_T_AV1] * Lc + tp[VM_T_AV2] * Lc * Lc;
        double num = bv - a * V;
        double den = bv + V;
        *dL = -(tp[VM_T_AV1] + 2.0 * tp[VM_T_AV2] * Lc) * V / den * dLc;
        *dV = (-a * den - num) / (den * den);
        return num / den;
    }
}

/* nf's law at 1/Lx, before the floor VM_NF_MIN */
VM_INLINE double vm_nf_law(const double *tp, double iLx)
{
    return tp[VM_T_NF0] + tp[VM_T_NF1] * (iLx - 1.0);
}

/* nf = nf0 + nf1 (1/Lx - 1) (floored); *dn = dnf/dLx */
VM_INLINE double vm_type_nf(const double *tp, double Lx, double *dn)
{
    double nf = vm_nf_law(tp, 1.0 / Lx);
    if (nf < VM_NF_MIN) { *dn = 0.0; return VM_NF_MIN; }
    *dn = -tp[VM_T_NF1] / (Lx * Lx);
    return nf;
}

/* Natural Continuous weights' denominator D = sum_{k: Ueff >= U_k} (Ueff - U_k)
 * (0 -> 1, SPEC 3) and dD/dUeff */
VM_INLINE double vm_nc_denominator(double Ueff, const double *uthr, int nu, double *dD)
{
    double D = 0.0;
    int nrec = 0, j;
    for (j = 0; j < nu; j++)
        if (Ueff >= uthr[j]) { D += Ueff - uthr[j]; nrec++; }
    if (D == 0.0) { *dD = 0.0; return 1.0; }
    *dD = (double)nrec;
    return D;
}

/* Yield's target (SPEC 4): Y' = (Yt - Y)/TY, Yt = 1 - cY (1 - exp(-|V|/VY)),
 * from ev = exp(-|V|/VY) */
VM_INLINE double vm_yield_target_ev(const double *tp, double ev)
{
    return 1.0 - tp[VM_T_CY] * (1.0 - ev);
}

/* ... from V; *ev = exp(-|V|/VY) (for the Jacobian) */
VM_INLINE double vm_yield_target(const double *tp, double V, double *ev)
{
    *ev = exp(-fabs(V) / tp[VM_T_VY]);
    return vm_yield_target_ev(tp, *ev);
}

/* Natural strategies' frequency envelope of a unit (SPEC 3) */
VM_INLINE double vm_envelope(const double *tp, double thr, double U)
{
    if (thr >= 1.0 || U < thr) return 0.0;
    return tp[VM_T_FMIN] + (tp[VM_T_FMAX] - tp[VM_T_FMIN]) * (U - thr) / (1.0 - thr);
}

#endif
