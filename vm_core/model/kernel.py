"""Compiled equations of the four recruitment strategies (SPEC sections 3, 4).

Everything here works on flat numeric arrays (see ``spec.ModelSpec.arrays``):

G  (float64[NG])        muscle-level constants, indices ``G_*`` below
TP (float64[nt, NTP])   fiber-type coefficients (time constants in seconds)
UT (int64[nu])          fiber-type index of each unit (rank order)
UP (float64[nu])        unit PCSA (fraction of the whole muscle; P_i for lumped)
UTHR (float64[nu])      unit recruitment threshold

State vector layout (both integrators use the same one)::

    y[0] L (L0)   y[1] V (L0/s)   y[2] Ueff (natural continuous only)
    y[3 + i]      Y of fiber type i
    y[3 + nt + 4 j + 0..3]   f_int, f_eff, S, Leff of unit j

Two integrators share the helpers: ``ref_rhs``/``ref_jac`` (right-hand side and
analytic Jacobian for scipy's BDF / Radau) and ``fast_run``/``fast_advance``
(fixed-step semi-implicit scheme, staggered Strang splitting: one pass over
the units per step advances their filters exactly with frozen time constants
from the middle of the previous step to the middle of this one and gathers
the per-type force coefficients there; the stiff (L, V) pair is solved by an
L-stable SDIRK2 with Newton on the 2x2 system, with substeps where its error
estimate asks for them). Non-smooth events are located within a step:
recruitment thresholds, the rise/fall switch, the sag switch.
"""
import math

import numpy as np
from numba import njit, prange

# --- G indices -------------------------------------------------------------
G_L0 = 0
G_L0T = 1
G_LMAX = 2
G_F0 = 3
G_MASS = 4
G_C1 = 5
G_K1 = 6
G_LR1 = 7
G_C2 = 8
G_K2 = 9
G_LR2 = 10
G_CT = 11
G_KT = 12
G_LRT = 13
G_ETA = 14
G_UR = 15
G_STRAT = 16
G_KM = 17
NG = 18

# --- TP columns --------------------------------------------------------------
T_OMEGA = 0
T_BETA = 1
T_RHO = 2
T_VMAX = 3
T_CV0 = 4
T_CV1 = 5
T_AV0 = 6
T_AV1 = 7
T_AV2 = 8
T_BV = 9
T_AF = 10
T_NF0 = 11
T_NF1 = 12
T_TL = 13
T_TF1 = 14
T_TF2 = 15
T_TF3 = 16
T_TF4 = 17
T_AS1 = 18
T_AS2 = 19
T_TS = 20
T_CY = 21
T_VY = 22
T_TY = 23
T_FMIN = 24
T_FMAX = 25
T_F05 = 26
T_P = 27
T_HASSAG = 28
T_HASYIELD = 29
T_THR = 30
NTP = 31

S_BC = 0   # natural-discrete-bc
S_ND = 1   # natural-discrete
S_NC = 2   # natural-continuous
S_FES = 3  # intramuscular-fes

LCLAMP_LO = 0.05    # curves of the contractile element use L clamped here
LCLAMP_HI = 3.0
NF_MIN = 1e-3
TF_MIN = 1e-6
U_OFF = 1e-300


@njit(cache=True, inline='always')
def softplus_sigmoid(x):
    """log(1 + e^x) and 1 / (1 + e^-x) from one exponential."""
    if x < -700.0:
        return 0.0, 0.0
    e = math.exp(-abs(x))
    if x >= 0.0:
        return x + math.log1p(e), 1.0 / (1.0 + e)
    return math.log1p(e), e / (1.0 + e)


@njit(cache=True, inline='always')
def tendon(G, lmt, L):
    """Fse (F0) and dFse/dL for musculotendon length lmt (cm)."""
    lse = (lmt - G[G_L0] * L) / G[G_L0T]
    x = (lse - G[G_LRT]) / G[G_KT]
    sp, sg = softplus_sigmoid(x)
    f = G[G_CT] * G[G_KT] * sp
    d = -G[G_CT] * sg * G[G_L0] / G[G_L0T]
    return f, d


@njit(cache=True, inline='always')
def pe1(G, L, V):
    x = (L / G[G_LMAX] - G[G_LR1]) / G[G_K1]
    sp, sg = softplus_sigmoid(x)
    f = G[G_C1] * G[G_K1] * sp + G[G_ETA] * V
    d = G[G_C1] * sg / G[G_LMAX]
    return f, d


@njit(cache=True, inline='always')
def pe2(G, L):
    arg = G[G_K2] * (L - G[G_LR2])
    c2 = G[G_C2]
    if (c2 <= 0.0 and arg <= 0.0) or (c2 >= 0.0 and arg >= 0.0):
        return 0.0, 0.0     # c2 (e^arg - 1) >= 0: the min(0, ...) is 0
    if arg > 700.0:
        arg = 700.0
    e = math.exp(arg)
    f = G[G_C2] * (e - 1.0)
    if f < 0.0:
        d = G[G_C2] * G[G_K2] * e
        if arg >= 700.0:
            d = 0.0
        return f, d
    return 0.0, 0.0


@njit(cache=True, inline='always')
def clampL(L):
    if L < LCLAMP_LO:
        return LCLAMP_LO, 0.0
    if L > LCLAMP_HI:
        return LCLAMP_HI, 0.0
    return L, 1.0


@njit(cache=True, inline='always')
def flfv(tp, Lc, dLc, V):
    """FL*FV and its derivatives with respect to L and V."""
    beta = tp[T_BETA]
    om = tp[T_OMEGA]
    rho = tp[T_RHO]
    lb = Lc ** beta
    w = (lb - 1.0) / om
    aw = abs(w)
    if aw > 0.0:
        p = aw ** rho
        fl = math.exp(-p)
        dfl = -fl * rho * p / aw * (1.0 if w > 0 else -1.0) * beta * lb / Lc / om * dLc
    else:
        fl = 1.0
        dfl = 0.0
    vmax = tp[T_VMAX]
    if V <= 0.0:
        c = tp[T_CV0] + tp[T_CV1] * Lc
        den = vmax + c * V
        lim = -1e-3 * abs(vmax)
        if den > lim:
            den = lim
            fv = (vmax - V) / den
            dfvV = -1.0 / den
            dfvL = 0.0
        else:
            fv = (vmax - V) / den
            dfvV = (-den - (vmax - V) * c) / (den * den)
            dfvL = -(vmax - V) * tp[T_CV1] * V / (den * den) * dLc
    else:
        bv = tp[T_BV]
        a = tp[T_AV0] + tp[T_AV1] * Lc + tp[T_AV2] * Lc * Lc
        num = bv - a * V
        den = bv + V
        fv = num / den
        dfvV = (-a * den - num) / (den * den)
        dfvL = -(tp[T_AV1] + 2.0 * tp[T_AV2] * Lc) * V / den * dLc
    return fl * fv, dfl * fv + fl * dfvL, fl * dfvV


@njit(cache=True, inline='always')
def fl_part(tp, Lc, dLc):
    """FL and dFL/dL (the length-only factor of flfv)."""
    beta = tp[T_BETA]
    om = tp[T_OMEGA]
    rho = tp[T_RHO]
    lb = Lc ** beta
    w = (lb - 1.0) / om
    aw = abs(w)
    if aw > 0.0:
        p = aw ** rho
        fl = math.exp(-p)
        return fl, -fl * rho * p / aw * (1.0 if w > 0 else -1.0) * beta * lb / Lc / om * dLc
    return 1.0, 0.0


@njit(cache=True, inline='always')
def fv_part(TP, i, Lc, dLc, V):
    """FV, dFV/dL, dFV/dV of fiber type i (as in flfv)."""
    vmax = TP[i, T_VMAX]
    if V <= 0.0:
        c = TP[i, T_CV0] + TP[i, T_CV1] * Lc
        den = vmax + c * V
        lim = -1e-3 * abs(vmax)
        if den > lim:
            den = lim
            return (vmax - V) / den, 0.0, -1.0 / den
        return ((vmax - V) / den, -(vmax - V) * TP[i, T_CV1] * V / (den * den) * dLc,
                (-den - (vmax - V) * c) / (den * den))
    bv = TP[i, T_BV]
    a = TP[i, T_AV0] + TP[i, T_AV1] * Lc + TP[i, T_AV2] * Lc * Lc
    num = bv - a * V
    den = bv + V
    return (num / den, -(TP[i, T_AV1] + 2.0 * TP[i, T_AV2] * Lc) * V / den * dLc,
            (-a * den - num) / (den * den))


@njit(cache=True)
def activation_af(tp, fe, S, Y, Lx, dLx):
    """Af and dAf/d(fe, S, Y, Lx); also 1 - Af computed without cancellation."""
    nf = tp[T_NF0] + tp[T_NF1] * (1.0 / Lx - 1.0)
    dnf = -tp[T_NF1] / (Lx * Lx) * dLx
    if nf < NF_MIN:
        nf = NF_MIN
        dnf = 0.0
    if fe <= 0.0 or S <= 0.0 or Y <= 0.0:
        return 0.0, 1.0, 0.0, 0.0, 0.0, 0.0
    z = Y * S * fe / (tp[T_AF] * nf)
    lz = math.log(z)
    arg = nf * lz
    if arg > 700.0:
        arg = 700.0
    q = math.exp(arg)
    om = math.exp(-q)
    af = -math.expm1(-q)
    dq_common = om * nf * q
    d_fe = dq_common / fe
    d_S = dq_common / S
    d_Y = dq_common / Y
    d_L = om * q * (lz - 1.0) * dnf
    return af, om, d_fe, d_S, d_Y, d_L


@njit(cache=True, inline='always')
def envelope(tp, thr, U):
    if thr >= 1.0 or U < thr:
        return 0.0
    return tp[T_FMIN] + (tp[T_FMAX] - tp[T_FMIN]) * (U - thr) / (1.0 - thr)


@njit(cache=True)
def interp_inputs(t, tg, lg, ug, fg):
    n = tg.shape[0]
    if t <= tg[0]:
        return lg[0], ug[0], fg[0]
    if t >= tg[n - 1]:
        return lg[n - 1], ug[n - 1], fg[n - 1]
    k = np.searchsorted(tg, t) - 1
    if k < 0:
        k = 0
    if k > n - 2:
        k = n - 2
    w = (t - tg[k]) / (tg[k + 1] - tg[k])
    return (lg[k] + w * (lg[k + 1] - lg[k]), ug[k] + w * (ug[k + 1] - ug[k]),
            fg[k] + w * (fg[k + 1] - fg[k]))


@njit(cache=True, inline='always')
def clip01(u):
    if u < 0.0:
        return 0.0
    if u > 1.0:
        return 1.0
    return u


# =============================================================================
# Reference mode: full right-hand side and analytic Jacobian
# =============================================================================
@njit(cache=True, inline='always')
def nc_denominator(Ueff, UTHR):
    """Natural Continuous weights' denominator sum_{k: Ueff >= U_k} (Ueff - U_k)
    (0 -> 1, SPEC 3) and its derivative in Ueff."""
    D = 0.0
    nrec = 0
    for j in range(UTHR.shape[0]):
        if Ueff >= UTHR[j]:
            D += Ueff - UTHR[j]
            nrec += 1
    if D == 0.0:
        return 1.0, 0.0
    return D, float(nrec)


@njit(cache=True)
def full_eval(lmt, U, fst, y, G, TP, UT, UP, UTHR, dy, J, want_jac):
    """dy = f(y); if want_jac, J = df/dy (dense, overwritten)."""
    strat = int(G[G_STRAT])
    nt = TP.shape[0]
    nu = UT.shape[0]
    base = 3 + nt
    L = y[0]
    V = y[1]
    Ueff = y[2]
    KM = G[G_KM]
    if want_jac:
        J[:, :] = 0.0
    Lc, dLc = clampL(L)
    fse, dfse = tendon(G, lmt, L)
    fp1, dfp1 = pe1(G, L, V)
    fp2, dfp2 = pe2(G, L)
    dy[0] = V
    dy[2] = 0.0
    if want_jac:
        J[0, 1] = 1.0
    # yield, per fiber type
    for i in range(nt):
        tp = TP[i]
        if tp[T_HASYIELD] > 0.5:
            ev = math.exp(-abs(V) / tp[T_VY])
            dy[3 + i] = (1.0 - tp[T_CY] * (1.0 - ev) - y[3 + i]) / tp[T_TY]
            if want_jac:
                J[3 + i, 3 + i] = -1.0 / tp[T_TY]
                sg = 1.0 if V > 0 else (-1.0 if V < 0 else 0.0)
                J[3 + i, 1] = -tp[T_CY] * ev * sg / tp[T_VY] / tp[T_TY]
        else:
            dy[3 + i] = 0.0
    # per-type FL*FV
    gl = np.empty(nt)
    gl_L = np.empty(nt)
    gl_V = np.empty(nt)
    for i in range(nt):
        a, b, c = flfv(TP[i], Lc, dLc, V)
        gl[i] = a
        gl_L[i] = b
        gl_V[i] = c
    # natural continuous weights
    W = np.zeros(nu)
    dW = np.zeros(nu)
    if strat == S_NC:
        TU = 0.03 if U >= Ueff else 0.15
        dy[2] = (U - Ueff) / TU
        if want_jac:
            J[2, 2] = -1.0 / TU
        D, dD = nc_denominator(Ueff, UTHR)
        for j in range(nu):
            if Ueff >= UTHR[j]:
                W[j] = (Ueff - UTHR[j]) / D
                dW[j] = 1.0 / D - (Ueff - UTHR[j]) * dD / (D * D)
    fce = fp1
    fce_L = dfp1
    fce_V = G[G_ETA]
    # FES pieces
    fes_B = fp1
    fes_BL = dfp1
    if want_jac:
        dB = np.zeros(y.shape[0])   # d(fes_B)/dy
        dce = np.zeros(y.shape[0])  # d(fce)/dy, excluding L and V handled separately
    else:
        dB = np.zeros(1)
        dce = np.zeros(1)
    if strat == S_FES:
        fce = 0.0
        fce_L = 0.0
        fce_V = 0.0
    for j in range(nu):
        i = UT[j]
        tp = TP[i]
        k = base + 4 * j
        fint = y[k]
        feff = y[k + 1]
        S = y[k + 2]
        Leff = y[k + 3]
        hs = tp[T_HASSAG] > 0.5
        hy = tp[T_HASYIELD] > 0.5
        Su = S if hs else 1.0
        Yu = y[3 + i] if hy else 1.0
        if strat == S_FES:
            fenv = fst / tp[T_F05]
            if fenv < 0.0:
                fenv = 0.0
            target = U
            fa = fenv
        else:
            fenv = envelope(tp, UTHR[j], U)
            target = fenv
            fa = feff
        if strat == S_BC:
            Lx = Leff
            dLx = 1.0
            if Lx < LCLAMP_LO:
                Lx = LCLAMP_LO
                dLx = 0.0
        else:
            Lx = Lc
            dLx = dLc
        af, om, a_fe, a_S, a_Y, a_L = activation_af(tp, fa, Su, Yu, Lx, dLx)
        if strat == S_FES:
            a_fe = 0.0
        if not hs:
            a_S = 0.0
        if not hy:
            a_Y = 0.0
        # rise and fall
        rise = (fint - feff) >= 0.0
        # dTf/d(L, feff, S, Y, Leff)
        tL = 0.0
        tfe = 0.0
        tS = 0.0
        tY = 0.0
        tLe = 0.0
        if rise:
            Tf = tp[T_TF1] * Lc * Lc + tp[T_TF2] * fenv
            tL = 2.0 * tp[T_TF1] * Lc * dLc
        else:
            if strat == S_FES:
                afx = 1.0 if U > 0.0 else 0.0
                Tf = (tp[T_TF3] + tp[T_TF4] * afx) / Lc
                tL = -Tf / Lc * dLc
            else:
                Tf = (tp[T_TF3] + tp[T_TF4] * af) / Lc
                tL = -Tf / Lc * dLc
                tfe = tp[T_TF4] * a_fe / Lc
                tS = tp[T_TF4] * a_S / Lc
                tY = tp[T_TF4] * a_Y / Lc
                if strat == S_BC:
                    tLe = tp[T_TF4] * a_L / Lc
                else:
                    tL += tp[T_TF4] * a_L / Lc
        if Tf < TF_MIN:
            Tf = TF_MIN
            tL = 0.0
            tfe = 0.0
            tS = 0.0
            tY = 0.0
            tLe = 0.0
        r1 = target - fint
        r2 = fint - feff
        dy[k] = r1 / Tf
        dy[k + 1] = r2 / Tf
        # sag
        if hs:
            if strat == S_FES:
                on = fenv > 0.1
            else:
                on = feff >= 0.1
            aS = tp[T_AS2] if on else tp[T_AS1]
            dy[k + 2] = (aS - S) / tp[T_TS]
        else:
            dy[k + 2] = 0.0
        # effective length
        if strat == S_BC:
            e = L - Leff
            den = tp[T_TL] * max(om, U_OFF)
            dy[k + 3] = e * e * e / den
        else:
            dy[k + 3] = 0.0
        if want_jac:
            iy = 3 + i
            invT2 = 1.0 / (Tf * Tf)
            # f_int row
            J[k, k] += -1.0 / Tf
            J[k, 0] += -r1 * invT2 * tL
            J[k, k + 1] += -r1 * invT2 * tfe
            J[k, k + 2] += -r1 * invT2 * tS
            J[k, iy] += -r1 * invT2 * tY
            J[k, k + 3] += -r1 * invT2 * tLe
            # f_eff row
            J[k + 1, k] += 1.0 / Tf
            J[k + 1, k + 1] += -1.0 / Tf - r2 * invT2 * tfe
            J[k + 1, 0] += -r2 * invT2 * tL
            J[k + 1, k + 2] += -r2 * invT2 * tS
            J[k + 1, iy] += -r2 * invT2 * tY
            J[k + 1, k + 3] += -r2 * invT2 * tLe
            if hs:
                J[k + 2, k + 2] = -1.0 / tp[T_TS]
            if strat == S_BC:
                e = L - Leff
                omg = max(om, U_OFF)
                den = tp[T_TL] * omg
                c3 = e * e * e / (tp[T_TL] * omg * omg)
                J[k + 3, 0] += 3.0 * e * e / den
                J[k + 3, k + 3] += -3.0 * e * e / den + c3 * a_L
                J[k + 3, k + 1] += c3 * a_fe
                J[k + 3, k + 2] += c3 * a_S
                J[k + 3, iy] += c3 * a_Y
        # force contributions
        if strat == S_BC or strat == S_ND:
            g = fp2 + gl[i]
            p = UP[j]
            fce += g * af * p
            fce_L += ((dfp2 + gl_L[i]) * af + (0.0 if strat == S_BC else g * a_L)) * p
            fce_V += gl_V[i] * af * p
            if want_jac:
                dce[k + 1] += g * a_fe * p
                dce[k + 2] += g * a_S * p
                dce[iy] += g * a_Y * p
                if strat == S_BC:
                    dce[k + 3] += g * a_L * p
        elif strat == S_NC:
            g = fp2 + gl[i]
            c = Ueff * W[j]
            fce += c * af * g
            fce_L += c * ((dfp2 + gl_L[i]) * af + g * a_L)
            fce_V += c * gl_V[i] * af
            if want_jac:
                dce[k + 1] += c * a_fe * g
                dce[k + 2] += c * a_S * g
                dce[iy] += c * a_Y * g
                dce[2] += (W[j] + Ueff * dW[j]) * af * g
        else:
            p = UP[j]
            fce += feff * p * af * gl[i]
            fce_L += feff * p * (a_L * gl[i] + af * gl_L[i])
            fce_V += feff * p * af * gl_V[i]
            fes_B += p * af * fp2
            fes_BL += p * (a_L * fp2 + af * dfp2)
            if want_jac:
                dce[k + 1] += p * af * gl[i]
                dce[k + 2] += feff * p * a_S * gl[i]
                dce[iy] += feff * p * a_Y * gl[i]
                dB[k + 2] += p * a_S * fp2
                dB[iy] += p * a_Y * fp2
    if strat == S_FES:
        if fes_B > 0.0:
            fce += fes_B
            fce_L += fes_BL
            fce_V += G[G_ETA]
            if want_jac:
                for m in range(dce.shape[0]):
                    dce[m] += dB[m]
    clipped = fce < 0.0
    if clipped:
        fce = 0.0
    dy[1] = KM * (fse - fce)
    if want_jac:
        J[1, 0] = KM * dfse
        if not clipped:
            J[1, 0] -= KM * fce_L
            J[1, 1] = -KM * fce_V
            for m in range(2, dce.shape[0]):
                J[1, m] = -KM * dce[m]
    return fse, fce


@njit(cache=True)
def ref_rhs(t, y, tg, lg, ug, fg, G, TP, UT, UP, UTHR):
    lmt, U, fst = interp_inputs(t, tg, lg, ug, fg)
    U = clip01(U)
    dy = np.empty_like(y)
    J = np.empty((1, 1))
    full_eval(lmt, U, fst, y, G, TP, UT, UP, UTHR, dy, J, False)
    return dy


@njit(cache=True)
def ref_jac(t, y, tg, lg, ug, fg, G, TP, UT, UP, UTHR):
    lmt, U, fst = interp_inputs(t, tg, lg, ug, fg)
    U = clip01(U)
    n = y.shape[0]
    dy = np.empty(n)
    J = np.empty((n, n))
    full_eval(lmt, U, fst, y, G, TP, UT, UP, UTHR, dy, J, True)
    return J


# =============================================================================
# Passive equilibrium and initial state
# =============================================================================
@njit(cache=True)
def passive_equilibrium(G, lmt):
    """L solving Fse = Fpe1 at V = 0 (all units off)."""
    lo = 1e-4
    hi = max(5.0, 2.0 * lmt / G[G_L0] + 1.0)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fs, _d = tendon(G, lmt, mid)
        fp, _d2 = pe1(G, mid, 0.0)
        if fs - fp > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    L = 0.5 * (lo + hi)
    # Newton polish
    for _ in range(5):
        fs, dfs = tendon(G, lmt, L)
        fp, dfp = pe1(G, L, 0.0)
        r = fs - fp
        d = dfs - dfp
        if d == 0.0:
            break
        Ln = L - r / d
        if not (Ln > lo - 1e-9 and Ln < hi + 1e-9):
            break
        L = Ln
    return L


@njit(cache=True)
def closed_form_L(G, lmt):
    kT = G[G_KT]
    k1 = G[G_K1]
    L0T = G[G_L0T]
    L0 = G[G_L0]
    N = -L0T * (kT / k1 * G[G_LR1] - G[G_LRT] - kT * math.log(G[G_C1] * k1 / (G[G_CT] * kT)))
    return (lmt - N) / (L0 * (1.0 + (kT / k1) * L0T / (G[G_LMAX] * L0)))


@njit(cache=True)
def init_state(G, TP, UT, lmt, exact):
    nt = TP.shape[0]
    nu = UT.shape[0]
    y = np.zeros(3 + nt + 4 * nu)
    if exact:
        y[0] = passive_equilibrium(G, lmt)
    else:
        y[0] = closed_form_L(G, lmt)
    for i in range(nt):
        y[3 + i] = 1.0
    for j in range(nu):
        k = 3 + nt + 4 * j
        y[k + 2] = TP[UT[j], T_AS1]
        y[k + 3] = 1.0
    return y


# =============================================================================
# Fast mode
# =============================================================================
@njit(cache=True, inline='always')
def cascade(fint, feff, g0, sl, T, tau):
    """Exact solution over tau of f_int' = (g - f_int)/T, f_eff' = (f_int - f_eff)/T
    with the target g = g0 + sl t linear in time and T constant."""
    sT = sl * T
    d1 = fint - (g0 - sT)
    d2 = feff - (g0 - 2.0 * sT)
    x = tau / T
    a = math.exp(-x)
    g1 = g0 + sl * tau
    return d1 * a + g1 - sT, (d2 + d1 * x) * a + g1 - 2.0 * sT


@njit(cache=True, inline='always')
def cascade_sw(fint, feff, g0, sl, Trise, Tfall, tau):
    """``cascade`` over tau with Tf = Trise while f_int >= f_eff, else Tfall
    (SPEC 4). A change of branch within tau is located by linear interpolation
    of f_int - f_eff and the rest of tau integrated on the other branch."""
    d0 = fint - feff
    rise = d0 >= 0.0
    T = Trise if rise else Tfall
    if T < TF_MIN:
        T = TF_MIN
    fi, fe = cascade(fint, feff, g0, sl, T, tau)
    d1 = fi - fe
    if (d1 >= 0.0) == rise:
        return fi, fe
    ts = tau * d0 / (d0 - d1)
    fi, fe = cascade(fint, feff, g0, sl, T, ts)
    T2 = Tfall if rise else Trise
    if T2 < TF_MIN:
        T2 = TF_MIN
    return cascade(fi, fe, g0 + sl * ts, sl, T2, tau - ts)


@njit(cache=True, inline='always')
def cascade_a(fint, feff, g0, sl, T, tau, x, a):
    """``cascade`` with x = tau / T and its decay a = exp(-x) given."""
    sT = sl * T
    d1 = fint - (g0 - sT)
    d2 = feff - (g0 - 2.0 * sT)
    g1 = g0 + sl * tau
    return d1 * a + g1 - sT, (d2 + d1 * x) * a + g1 - 2.0 * sT


@njit(cache=True, inline='always')
def cascade_m(fint, feff, g0, sl, Trise, Tfall, tau, Tm, xm, am):
    """``cascade_sw`` reusing a known decay: xm = tau / Tm, am = exp(-xm) for
    this tau (Tm = 0: none known). Returns f_int, f_eff and the (T, x, decay)
    to reuse for a next piece of the same length (T = 0 after a branch change)."""
    d0 = fint - feff
    rise = d0 >= 0.0
    T = Trise if rise else Tfall
    if T < TF_MIN:
        T = TF_MIN
    if T == Tm:
        x = xm
        a = am
    else:
        x = tau / T
        a = math.exp(-x)
    fi, fe = cascade_a(fint, feff, g0, sl, T, tau, x, a)
    d1 = fi - fe
    if (d1 >= 0.0) == rise:
        return fi, fe, T, x, a
    ts = tau * d0 / (d0 - d1)
    fi, fe = cascade(fint, feff, g0, sl, T, ts)
    T2 = Tfall if rise else Trise
    if T2 < TF_MIN:
        T2 = TF_MIN
    fi, fe = cascade(fi, fe, g0 + sl * ts, sl, T2, tau - ts)
    return fi, fe, 0.0, 0.0, 1.0


@njit(cache=True, inline='always')
def advance_piece(bc, fint, feff, Su, Ya, leff, ua, ub, su, tau, thr, fmin, kk, tfr, triseT,
                  tf3, tf4, tfall, tp, nf_t, inv_t, Tm, xm, am, om):
    """A recruited-or-active unit's (f_int, f_eff) over one piece of linear
    activation ua -> ub of length tau (a natural strategy): the envelope
    target linear in time, its threshold crossing located exactly, the rise
    time constant triseT while on (frozen over the unit interval), tfr while
    off, the fall one tfall; su = (ub - ua) / tau, kk the envelope's slope.
    Returns f_int, f_eff, 1 - Af (for the effective length) and the decay to
    reuse (``cascade_m``)."""
    if thr >= 1.0:
        fi, fe, Tm, xm, am = cascade_m(fint, feff, 0.0, 0.0, tfr, tfall, tau, Tm, xm, am)
        return fi, fe, om, Tm, xm, am
    aon = ua >= thr
    bon = ub >= thr
    if aon == bon:
        if aon:
            fi, fe, Tm, xm, am = cascade_m(fint, feff, fmin + kk * (ua - thr), kk * su, triseT,
                                           tfall, tau, Tm, xm, am)
        else:
            fi, fe, Tm, xm, am = cascade_m(fint, feff, 0.0, 0.0, tfr, tfall, tau, Tm, xm, am)
        return fi, fe, om, Tm, xm, am
    # the threshold is crossed at ts: two sub-pieces; Af for the second one's
    # fall branch from the state after the first
    ts = (thr - ua) / (ub - ua) * tau
    if ts < 0.0:
        ts = 0.0
    if ts > tau:
        ts = tau
    sl = kk * su
    tf2 = tp[T_TF2]
    if aon:
        g0 = fmin + kk * (ua - thr)
        fenv = g0 + 0.5 * sl * ts
        fi, fe = cascade_sw(fint, feff, g0, sl, tfr + tf2 * fenv, tfall, ts)
        af2, om = unit_af(bc, fe, Su, Ya, leff, tp, nf_t, inv_t)
        fi, fe = cascade_sw(fi, fe, 0.0, 0.0, tfr, tf3 + tf4 * af2, tau - ts)
    else:
        fi, fe = cascade_sw(fint, feff, 0.0, 0.0, tfr, tfall, ts)
        g0 = fmin
        fenv = g0 + 0.5 * sl * (tau - ts)
        af2, om = unit_af(bc, fe, Su, Ya, leff, tp, nf_t, inv_t)
        fi, fe = cascade_sw(fi, fe, g0, sl, tfr + tf2 * fenv, tf3 + tf4 * af2, tau - ts)
    return fi, fe, om, 0.0, 0.0, 1.0


@njit(cache=True, inline='always')
def af_from_x(x, nf):
    """Af = 1 - exp(-x^nf) for x > 0; returns Af, 1 - Af, q = x^nf, log x
    (one log and one exp or expm1: the smaller of Af and 1 - Af is computed
    directly, the other as its complement)."""
    lz = math.log(x)
    arg = nf * lz
    if arg > 700.0:
        arg = 700.0
    q = math.exp(arg)
    if q < 0.6931471805599453:
        af = -math.expm1(-q)
        om = 1.0 - af
    else:
        om = math.exp(-q)
        af = 1.0 - om
    return af, om, q, lz


@njit(cache=True, inline='always')
def type_nf(tp, Lx):
    nf = tp[T_NF0] + tp[T_NF1] * (1.0 / Lx - 1.0)
    if nf < NF_MIN:
        return NF_MIN, 0.0
    return nf, -tp[T_NF1] / (Lx * Lx)


# layout of the work array A (see work_size): [0, 2 nt) the per-type
# aggregates, [2 nt, 3 nt) Y at the middle of the unit interval, [3 nt, 4 nt)
# dY/dt, [4 nt, 5 nt) the L where FL was last evaluated, [5 nt, 6 nt) FL there,
# then 4 entries per unit (the Af cache): Af, 1 - Af, dAf/dL, dAf/dt,
# then 2 per fiber type: FL and dFL/dL (the (L, V) solve takes FL linear in L)
UNIT_OFF = 6
FL_REUSE = 1e-4     # L0


@njit(cache=True, inline='always')
def unit_af(bc, fe, Su, Yu, leff, tp, nf_t, inv_t):
    """Af and 1 - Af of one unit from its f_eff, sag S and yield Y (SPEC 4):
    nf at the unit's own effective length *leff* in the Brown & Cheng model
    (*bc*), else the fiber type's nf_t with inv_t = 1/(af nf_t).  (0, 1) when
    the unit does not fire."""
    if fe <= 0.0 or Su <= 0.0 or Yu <= 0.0:
        return 0.0, 1.0
    if bc:
        Lx = leff if leff > LCLAMP_LO else LCLAMP_LO
        nfu, dn = type_nf(tp, Lx)
        x = Yu * Su * fe / (tp[T_AF] * nfu)
    else:
        nfu = nf_t
        x = Yu * Su * fe * inv_t
    af, om, q, lz = af_from_x(x, nfu)
    return af, om


@njit(cache=True)
def work_size(nt, nu):
    return (UNIT_OFF + 2) * nt + 4 * nu


@njit(cache=True, inline='always')
def ueff_advance(Ueff, ua, ub, tau):
    """Natural Continuous: Ueff over tau with U linear from ua to ub (exact,
    T_U by the direction at the middle of the piece)."""
    TU = 0.03 if 0.5 * (ua + ub) >= Ueff else 0.15
    sT = (ub - ua) / tau * TU
    return (Ueff - (ua - sT)) * math.exp(-tau / TU) + ub - sT


@njit(cache=True)
def units_pass(tau1, tau2, L, V, ua, uk, ub, f_adv, f_new, y, G, TP, UT, UP, UTHR, A, dA, C, dC,
               use_cache, Lref, tx):
    """The unit side of one step, in one pass over the units (staggered Strang
    splitting: the unit filters live at the middles of the (L, V) steps).

    1. Advance Y, Ueff and every unit's filters over tau = tau1 + tau2 with
       (L, V) frozen, the activation linear from ua to uk over tau1 (up to the
       sample between two steps), then to ub over tau2 (recruitment
       thresholds located exactly, a change of the rise/fall branch located),
       time constants frozen (exact solutions). Af for the fall branch and the effective
       length: from the cache in A (computed tx seconds before the middle of
       this interval, at fascicle length Lref; linear in time and in L) if
       use_cache, else from the state.
    2. At the new state (activation ub, frequency f_new) the per fiber type
       coefficients of the CE force for the (L, V) solve, with their rates:
       discrete / continuous: Fce = Fpe1 + sum_i a_i (Fpe2 + FLFV_i)
       FES: Fce = sum_i a_i FLFV_i + max(0, Fpe1 + Fpe2 sum_i c_i)
       a_i = A[i] + dA[i] (L - L_now) + A[nt + i] t,  c_i likewise with C, dC;
       and each unit's Af, 1 - Af, dAf/dL, dAf/dt as the next cache.
    """
    strat = int(G[G_STRAT])
    nt = TP.shape[0]
    nu = UT.shape[0]
    base = 3 + nt
    off = UNIT_OFF * nt
    bc = strat == S_BC
    fes = strat == S_FES
    nc = strat == S_NC
    Lc, dLc = clampL(L)
    tau = tau1 + tau2
    dl = L - Lref
    for i in range(2 * nt):
        A[i] = 0.0
        dA[i] = 0.0
        C[i] = 0.0
        dC[i] = 0.0
    ofl = off + 4 * nu
    for i in range(nt):
        # FL is recomputed when L has moved by more than FL_REUSE from where it
        # was last evaluated, else taken linear from there (error < 1e-7)
        lb = A[4 * nt + i]
        if abs(L - lb) < FL_REUSE and dLc == 1.0:
            A[ofl + 2 * i] = A[5 * nt + i] + A[ofl + 2 * i + 1] * (L - lb)
        else:
            fl, dfl = fl_part(TP[i], Lc, dLc)
            A[4 * nt + i] = L
            A[5 * nt + i] = fl
            A[ofl + 2 * i] = fl
            A[ofl + 2 * i + 1] = dfl
    # yield (one per fiber type, depends on V only): the units advance with its
    # value at the middle of the interval, the new Af takes the new value
    for i in range(nt):
        if TP[i, T_HASYIELD] > 0.5:
            yo = y[3 + i]
            yt = 1.0 - TP[i, T_CY] * (1.0 - math.exp(-abs(V) / TP[i, T_VY]))
            yn = yt + (yo - yt) * math.exp(-tau / TP[i, T_TY])
            y[3 + i] = yn
            A[2 * nt + i] = 0.5 * (yo + yn)
            A[3 * nt + i] = (yt - yn) / TP[i, T_TY]     # dY/dt at the new state
        else:
            A[2 * nt + i] = 1.0
            A[3 * nt + i] = 0.0
    D = 1.0
    dD = 0.0
    dUe = 0.0
    Ueff = 0.0
    if nc:
        Ueff = y[2]
        if tau1 > 0.0:
            Ueff = ueff_advance(Ueff, ua, uk, tau1)
        Ueff = ueff_advance(Ueff, uk, ub, tau2)
        y[2] = Ueff
        D, dD = nc_denominator(Ueff, UTHR)
        TU = 0.03 if ub >= Ueff else 0.15
        dUe = (ub - Ueff) / TU
    icur = -1
    tp = TP[0]
    hs = False
    hy = False
    Ya = 1.0
    Yn = 1.0
    dY = 0.0
    tfr = 0.0
    tf2 = 0.0
    tf3 = 0.0
    tf4 = 0.0
    nf_t = 1.0
    dnf_t = 0.0
    inv_t = 1.0
    eS = 1.0
    aS1 = 0.0
    aS2 = 0.0
    iTS = 0.0
    eL = 0.0
    fmin = 0.0
    fdel = 0.0
    fenv_a = 0.0
    fenv_n = 0.0
    uon_n = 1.0 if ub > 0.0 else 0.0
    same = tau1 == tau2
    su1 = (uk - ua) / tau1 if tau1 > 0.0 else 0.0
    su2 = (ub - uk) / tau2
    for j in range(nu):
        i = UT[j]
        if i != icur:
            icur = i
            tp = TP[i]
            hs = tp[T_HASSAG] > 0.5
            hy = tp[T_HASYIELD] > 0.5
            Ya = A[2 * nt + i]
            Yn = y[3 + i] if hy else 1.0
            dY = A[3 * nt + i]
            tfr = tp[T_TF1] * Lc * Lc
            tf2 = tp[T_TF2]
            tf3 = tp[T_TF3] / Lc
            tf4 = tp[T_TF4] / Lc
            nf_t, dnf_t = type_nf(tp, Lc)
            dnf_t *= dLc
            inv_t = 1.0 / (tp[T_AF] * nf_t)
            iTS = 1.0 / tp[T_TS] if hs else 0.0
            eS = math.exp(-tau * iTS) if hs else 1.0
            aS1 = tp[T_AS1]
            aS2 = tp[T_AS2]
            eL = 2.0 * tau / tp[T_TL]
            fmin = tp[T_FMIN]
            fdel = tp[T_FMAX] - tp[T_FMIN]
            if fes:
                fenv_a = f_adv / tp[T_F05]
                if fenv_a < 0.0:
                    fenv_a = 0.0
                fenv_n = f_new / tp[T_F05]
                if fenv_n < 0.0:
                    fenv_n = 0.0
        k = base + 4 * j
        ku = off + 4 * j
        fint = y[k]
        feff = y[k + 1]
        S = y[k + 2]
        thr = UTHR[j]
        kk = fdel / (1.0 - thr) if thr < 1.0 else 0.0    # the envelope's slope in U
        om = 1.0
        # ---- 1. advance over tau1 + tau2 (Tm, xm, am: a decay to reuse)
        fi = fint
        fe = feff
        Tm = 0.0
        xm = 0.0
        am = 1.0
        if fes:
            # the target is U itself; the rise time constant at the frequency
            # (the fall branch's Af is 1 while U > 0: U > 0 within a piece
            # unless it is 0 at both ends)
            trT = tfr + tf2 * fenv_a
            if tau1 > 0.0:
                tfT = (tp[T_TF3] + (tp[T_TF4] if ua > 0.0 or uk > 0.0 else 0.0)) / Lc
                fi, fe, Tm, xm, am = cascade_m(fi, fe, ua, su1, trT, tfT, tau1, 0.0, 0.0, 1.0)
            if not same:
                Tm = 0.0
            tfT = (tp[T_TF3] + (tp[T_TF4] if uk > 0.0 or ub > 0.0 else 0.0)) / Lc
            fi, fe, Tm, xm, am = cascade_m(fi, fe, uk, su2, trT, tfT, tau2, Tm, xm, am)
        elif fint == 0.0 and feff == 0.0 and (thr >= 1.0 or (ua < thr and uk < thr and ub < thr)):
            # at rest and not recruited over the interval: f_int = f_eff = 0 stay 0
            fi = 0.0
            fe = 0.0
        else:
            Su = S if hs else 1.0
            leff = y[k + 3] if bc else 1.0
            if use_cache:
                rate = A[ku + 3] * tx
                af = A[ku] + rate
                om = A[ku + 1] - rate
                if not bc:
                    af += A[ku + 2] * dl
            else:
                af, om = unit_af(bc, feff, Su, Ya, leff, tp, nf_t, inv_t)
            tfall = tf3 + tf4 * af
            # the rise time constant frozen over the interval, at its middle
            triseT = tfr + tf2 * (fmin + kk * (uk - thr)) if uk >= thr and thr < 1.0 else tfr
            if tau1 > 0.0:
                fi, fe, om, Tm, xm, am = advance_piece(bc, fi, fe, Su, Ya, leff, ua, uk, su1, tau1,
                                                       thr, fmin, kk, tfr, triseT, tf3, tf4,
                                                       tfall, tp, nf_t, inv_t, 0.0, 0.0, 1.0, om)
            if not same:
                Tm = 0.0
            fi, fe, om, Tm, xm, am = advance_piece(bc, fi, fe, Su, Ya, leff, uk, ub, su2, tau2,
                                                   thr, fmin, kk, tfr, triseT, tf3, tf4, tfall,
                                                   tp, nf_t, inv_t, Tm, xm, am, om)
        y[k] = fi
        y[k + 1] = fe
        if hs:
            if fes:
                on = fenv_a > 0.1
            else:
                on = feff >= 0.1
            aSx = aS2 if on else aS1
            if not fes and on != (fe >= 0.1):
                # f_eff crosses 0.1 within the interval: switch the sag target there
                ts = tau * (0.1 - feff) / (fe - feff)
                S = aSx + (S - aSx) * math.exp(-ts * iTS)
                aSx = aS1 if on else aS2
                S = aSx + (S - aSx) * math.exp(-(tau - ts) * iTS)
            else:
                S = aSx + (S - aSx) * eS
            y[k + 2] = S
        if bc:
            e = L - y[k + 3]
            y[k + 3] = L - e / math.sqrt(1.0 + e * e * eL / max(om, U_OFF))
        # ---- 2. the argument of the new state's Af (Af itself in a tight loop
        # below, where the exponentials of successive units overlap)
        Su = S if hs else 1.0
        fa = fenv_n if fes else fe
        if fa <= 0.0 or Su <= 0.0 or Yn <= 0.0:
            A[ku] = 0.0     # Af = 0 and all its derivatives vanish
            continue
        if bc:
            Leff = y[k + 3]
            nfu, dn = type_nf(tp, Leff if Leff > LCLAMP_LO else LCLAMP_LO)
            A[ku] = Yn * Su * fa / (tp[T_AF] * nfu)
        else:
            nfu = nf_t
            A[ku] = Yn * Su * fa * inv_t
        A[ku + 1] = nfu
    # ---- 3. Af = 1 - exp(-x^nf): A[ku..] = Af, 1 - Af, nf x^nf, x^nf (ln x - 1)
    for j in range(nu):
        ku = off + 4 * j
        x = A[ku]
        if x > 0.0:
            nfu = A[ku + 1]
            af, om, q, lz = af_from_x(x, nfu)
            A[ku] = af
            A[ku + 1] = om
            A[ku + 2] = q * nfu
            A[ku + 3] = q * (lz - 1.0)
        else:
            A[ku] = 0.0
            A[ku + 1] = 1.0
            A[ku + 2] = 0.0
            A[ku + 3] = 0.0
    # ---- 4. rates of the unit states, the cache and the aggregates
    icur = -1
    for j in range(nu):
        i = UT[j]
        if i != icur:
            icur = i
            tp = TP[i]
            hs = tp[T_HASSAG] > 0.5
            hy = tp[T_HASYIELD] > 0.5
            Yn = y[3 + i] if hy else 1.0
            dY = A[3 * nt + i]
            tfr = tp[T_TF1] * Lc * Lc
            tf2 = tp[T_TF2]
            tf3 = tp[T_TF3] / Lc
            tf4 = tp[T_TF4] / Lc
            nf_t, dnf_t = type_nf(tp, Lc)
            dnf_t *= dLc
            iTS = 1.0 / tp[T_TS] if hs else 0.0
            aS1 = tp[T_AS1]
            aS2 = tp[T_AS2]
            fmin = tp[T_FMIN]
            fdel = tp[T_FMAX] - tp[T_FMIN]
            if fes:
                fenv_n = f_new / tp[T_F05]
                if fenv_n < 0.0:
                    fenv_n = 0.0
        ku = off + 4 * j
        qn = A[ku + 2]
        if qn == 0.0:
            continue    # no Af (the cache entries are all 0 but 1 - Af = 1)
        af = A[ku]
        om = A[ku + 1]
        dq_common = om * qn
        aL = 0.0 if bc else om * A[ku + 3] * dnf_t
        k = base + 4 * j
        fint = y[k]
        feff = y[k + 1]
        S = y[k + 2]
        thr = UTHR[j]
        if fint - feff >= 0.0:
            if fes:
                fenv = fenv_n
            elif ub >= thr and thr < 1.0:
                fenv = fmin + fdel / (1.0 - thr) * (ub - thr)
            else:
                fenv = 0.0
            Tf = tfr + tf2 * fenv
        elif fes:
            Tf = (tp[T_TF3] + tp[T_TF4] * uon_n) / Lc
        else:
            Tf = tf3 + tf4 * af
        if Tf < TF_MIN:
            Tf = TF_MIN
        dfe = (fint - feff) / Tf
        dsy = 0.0
        if hs:
            if fes:
                on = fenv_n > 0.1
            else:
                on = feff >= 0.1
            aSx = aS2 if on else aS1
            dsy = dq_common / S * (aSx - S) * iTS
        if hy:
            dsy += dq_common / Yn * dY
        if fes:
            daf = dsy
        else:
            daf = dq_common / feff * dfe + dsy
        A[ku + 2] = aL
        A[ku + 3] = daf
        if nc and Ueff < thr:
            continue
        p = UP[j]
        if fes:
            A[i] += feff * p * af
            dA[i] += feff * p * aL
            C[i] += p * af
            dC[i] += p * aL
            A[nt + i] += p * (dfe * af + feff * dsy)
            C[nt + i] += p * dsy
        elif nc:
            w = Ueff * (Ueff - thr) / D
            dw = ((Ueff - thr) / D + Ueff * (1.0 / D - (Ueff - thr) * dD / (D * D))) * dUe
            A[i] += w * af
            dA[i] += w * aL
            A[nt + i] += w * daf + dw * af
        else:
            A[i] += af * p
            dA[i] += aL * p
            A[nt + i] += daf * p


@njit(cache=True, inline='always')
def lv_force(L, V, Lref, tau, G, TP, A, dA, C, dC, fes):
    """CE force and derivatives in (L, V) with the unit aggregates frozen
    (linear in L - Lref and in time tau)."""
    nt = TP.shape[0]
    ofl = A.shape[0] - 2 * nt
    Lc, dLc = clampL(L)
    fp1, dfp1 = pe1(G, L, V)
    fp2, dfp2 = pe2(G, L)
    dl = L - Lref
    if not fes:
        f = fp1
        fL = dfp1
        fV = G[G_ETA]
        for i in range(nt):
            a = A[i] + dA[i] * dl + A[nt + i] * tau
            if a == 0.0 and dA[i] == 0.0:
                continue
            dfl = A[ofl + 2 * i + 1]
            fl = A[ofl + 2 * i] + dfl * dl
            fv, fvL, fvV = fv_part(TP, i, Lc, dLc, V)
            g = fl * fv
            gL = dfl * fv + fl * fvL
            gV = fl * fvV
            f += a * (fp2 + g)
            fL += dA[i] * (fp2 + g) + a * (dfp2 + gL)
            fV += a * gV
    else:
        f = 0.0
        fL = 0.0
        fV = 0.0
        csum = 0.0
        dcsum = 0.0
        for i in range(nt):
            a = A[i] + dA[i] * dl + A[nt + i] * tau
            csum += C[i] + dC[i] * dl + C[nt + i] * tau
            dcsum += dC[i]
            if a == 0.0 and dA[i] == 0.0:
                continue
            dfl = A[ofl + 2 * i + 1]
            fl = A[ofl + 2 * i] + dfl * dl
            fv, fvL, fvV = fv_part(TP, i, Lc, dLc, V)
            g = fl * fv
            gL = dfl * fv + fl * fvL
            gV = fl * fvV
            f += a * g
            fL += dA[i] * g + a * gL
            fV += a * gV
        b = fp1 + fp2 * csum
        if b > 0.0:
            f += b
            fL += dfp1 + dfp2 * csum + fp2 * dcsum
            fV += G[G_ETA]
    if f < 0.0:
        return 0.0, 0.0, 0.0
    return f, fL, fV


@njit(cache=True, inline='always')
def lv_stage(h, gam, L0s, V0s, kL, kV, t_lmt, tau, Lg, Vg, Lref, G, TP, A, dA, C, dC, fes):
    """Solve L = L0s + kL + h gam V, V = V0s + kV + h gam KM (Fse - Fce) (Newton)."""
    KM = G[G_KM]
    L = Lg
    V = Vg
    hg = h * gam
    for it in range(30):
        fse, dfse = tendon(G, t_lmt, L)
        fce, fL, fV = lv_force(L, V, Lref, tau, G, TP, A, dA, C, dC, fes)
        fv_ = KM * (fse - fce)
        r1 = L - L0s - kL - hg * V
        r2 = V - V0s - kV - hg * fv_
        j11 = 1.0
        j12 = -hg
        j21 = -hg * KM * (dfse - fL)
        j22 = 1.0 + hg * KM * fV
        det = j11 * j22 - j12 * j21
        dL = (r1 * j22 - j12 * r2) / det
        dV = (j11 * r2 - j21 * r1) / det
        L -= dL
        V -= dV
        if abs(dL) < NEWTON_TOL_L * (1.0 + abs(L)) and abs(dV) < NEWTON_TOL_V * (1.0 + abs(V)):
            break
    # the stage derivative from the stage equation itself (no extra evaluation)
    return L, V, (V - V0s - kV) / hg, dfse


NEWTON_TOL_L = 1e-7
NEWTON_TOL_V = 1e-5
GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
# (L, V) substeps: the step's force error is estimated as the tendon stiffness
# times the first-order embedded estimate of the L error, h |V2 - V1| (it
# scales as h^2); the step is redone with enough substeps to bring it below
# this (F0). Fast events (a slack tendon caught up, a velocity jump) get
# substeps, smooth motion does not.
LV_TOL = 2e-4
LV_MAXSUB = 32
LV_KMIN = 20.0     # F0/L0: the stiffness floor of the estimate (a slack tendon)
# plan[0] input velocity, [1] refinement time left, [2] last acceleration,
# [3] the fascicle length of the Af cache, [4] 1 once the unit filters are
# staggered (at the middle of the last step) and the cache filled, [5] the
# time from the unit filters to the end of the last step, [6], [7] the
# activation and frequency at the unit filters' time
PLAN_SIZE = 8


@njit(cache=True)
def lv_sdirk(h, nlv, Ln, Vn, an, lmt0, lmt1, Lref, G, TP, A, dA, C, dC, fes):
    """(L, V) over h by nlv SDIRK2 substeps from (Ln, Vn), an the acceleration
    at the start (for the first stage's predictor). Returns L, V, the
    acceleration at the end and the error estimate (F0, see LV_TOL)."""
    g = GAMMA
    hh = h / nlv
    hg = hh * g
    est = 0.0
    for sub in range(nlv):
        la = lmt0 + (lmt1 - lmt0) * (sub + g) / nlv
        lb = lmt0 + (lmt1 - lmt0) * (sub + 1.0) / nlv
        ta = (sub + g) * hh - 0.5 * h
        tb = (sub + 1.0) * hh - 0.5 * h
        L1, V1, a1, d1 = lv_stage(hh, g, Ln, Vn, 0.0, 0.0, la, ta, Ln + hg * Vn, Vn + hg * an,
                                  Lref, G, TP, A, dA, C, dC, fes)
        kL = hh * (1.0 - g) * V1
        kV = hh * (1.0 - g) * a1
        L2, V2, a2, d2 = lv_stage(hh, g, Ln, Vn, kL, kV, lb, tb, Ln + kL + hg * V1,
                                  Vn + kV + hg * a1, Lref, G, TP, A, dA, C, dC, fes)
        e = max(abs(d1), abs(d2), LV_KMIN) * hh * abs(V2 - V1)
        if e > est:
            est = e
        Ln = L2
        Vn = V2
        an = a2
    return Ln, Vn, an, est


@njit(cache=True)
def fast_step(h, lmt0, lmt1, u0, u1, f0, f1, y, G, TP, UT, UP, UTHR, A, dA, C, dC, plan):
    """One internal step of length h; inputs go linearly from (lmt0, u0, f0)
    to (lmt1, u1, f1). y, the cache A and plan are updated in place. Returns
    the (L, V) error estimate of the step taken in one piece (see LV_TOL).

    Staggered Strang splitting: the unit filters are advanced from the middle
    of the previous step to the middle of this one (the first step after a
    reset: from its start), (L, V) frozen at the start of the step; then
    (L, V) over the step by SDIRK2 with the unit aggregates of the middle,
    linear in time and in L."""
    uh = 0.5 * (u0 + u1)
    fh = 0.5 * (f0 + f1)
    if plan[4] < 0.5:
        # the unit filters are at the start of this step (a fresh state)
        units_pass(0.0, 0.5 * h, y[0], y[1], u0, u0, uh, f0 + 0.25 * (f1 - f0), fh, y, G, TP,
                   UT, UP, UTHR, A, dA, C, dC, False, y[0], 0.0)
    else:
        t1 = plan[5]
        units_pass(t1, 0.5 * h, y[0], y[1], plan[6], u0, uh, f0, fh, y, G, TP, UT, UP, UTHR, A,
                   dA, C, dC, True, plan[3], 0.5 * (t1 + 0.5 * h))
    Lref = y[0]
    plan[3] = Lref
    plan[4] = 1.0
    plan[5] = 0.5 * h
    plan[6] = uh
    plan[7] = fh
    fes = int(G[G_STRAT]) == S_FES
    an = plan[2]
    Ln, Vn, a, est = lv_sdirk(h, 1, y[0], y[1], an, lmt0, lmt1, Lref, G, TP, A, dA, C, dC, fes)
    est1 = est
    if est > LV_TOL:
        nlv = int(math.ceil(math.sqrt(est / LV_TOL)))
        if nlv < 2:
            nlv = 2
        if nlv > LV_MAXSUB:
            nlv = LV_MAXSUB
        Ln, Vn, a, est = lv_sdirk(h, nlv, y[0], y[1], an, lmt0, lmt1, Lref, G, TP, A, dA, C,
                                  dC, fes)
    y[0] = Ln
    y[1] = Vn
    plan[2] = a
    return est1


KINK_TOL = 0.05     # L0/s: a change of input velocity larger than this ...
REFINE_T = 0.02     # s: ... is followed by this long ...
REFINE_F = 8.0      # ... at an internal step hmax / REFINE_F (the mass-tendon ringing)


@njit(cache=True)
def plan_interval(dt, l0, l1, prev_s, refine_left, hmax, L0):
    """Number of internal steps for one input interval, the interval's input
    velocity and the refinement time left afterwards."""
    sl = (l1 - l0) / dt
    if abs(sl - prev_s) / L0 > KINK_TOL:
        refine_left = REFINE_T
    hk = hmax
    if refine_left > 0.0:
        hk = hmax / REFINE_F
        refine_left -= dt
    ns = int(math.ceil(dt / hk - 1e-9))
    if ns < 1:
        ns = 1
    return ns, sl, refine_left


@njit(cache=True)
def fast_advance(dt, lmt0, lmt1, u0, u1, f0, f1, y, G, TP, UT, UP, UTHR, hmax, A, dA, C, dC,
                 plan):
    """One input interval. plan[0] = previous input velocity (cm/s),
    plan[1] = refinement time left, plan[2..5] integrator state; all updated."""
    ns, sl, rl = plan_interval(dt, lmt0, lmt1, plan[0], plan[1], hmax, G[G_L0])
    plan[0] = sl
    plan[1] = rl
    for s in range(ns):
        w0 = s / ns
        w1 = (s + 1) / ns
        fast_step(dt / ns, lmt0 + w0 * (lmt1 - lmt0), lmt0 + w1 * (lmt1 - lmt0),
                  u0 + w0 * (u1 - u0), u0 + w1 * (u1 - u0),
                  f0 + w0 * (f1 - f0), f0 + w1 * (f1 - f0),
                  y, G, TP, UT, UP, UTHR, A, dA, C, dC, plan)
    fse, d = tendon(G, lmt1, y[0])
    return fse


@njit(cache=True)
def fast_run(tg, lg, ug, fg, y, G, TP, UT, UP, UTHR, hmax, out_f, out_L, out_V, plan, A):
    """Integrate over the sample grid; y, plan and the Af cache A hold the
    state at tg[0] on entry and the state at tg[-1] on exit. Outputs Fse (F0),
    L, V at each sample."""
    nt = TP.shape[0]
    dA = np.zeros(2 * nt)
    C = np.zeros(2 * nt)
    dC = np.zeros(2 * nt)
    n = tg.shape[0]
    fse, d = tendon(G, lg[0], y[0])
    out_f[0] = fse
    out_L[0] = y[0]
    out_V[0] = y[1]
    for k in range(n - 1):
        fse = fast_advance(tg[k + 1] - tg[k], lg[k], lg[k + 1], ug[k], ug[k + 1], fg[k],
                           fg[k + 1], y, G, TP, UT, UP, UTHR, hmax, A, dA, C, dC, plan)
        out_f[k + 1] = fse
        out_L[k + 1] = y[0]
        out_V[k + 1] = y[1]


@njit(cache=True, parallel=True)
def batch_run(tg, LG, UG, FG, Y0, GG, TPS, UTS, UPS, UTHRS, NUS, hmax, OUT, OUTL, OUTV):
    """Many models at once. Row m of each 2-D array belongs to model m; unit
    arrays are padded, NUS[m] gives the unit count. OUT[m, :] = Fse (F0),
    OUTL, OUTV: fascicle length and velocity."""
    M = GG.shape[0]
    for m in prange(M):
        nu = NUS[m]
        y = Y0[m, :3 + TPS.shape[1] + 4 * nu].copy()
        plan = np.zeros(PLAN_SIZE)
        A = np.zeros(work_size(TPS.shape[1], nu))
        fast_run(tg, LG[m], UG[m], FG[m], y, GG[m], TPS[m], UTS[m, :nu], UPS[m, :nu],
                 UTHRS[m, :nu], hmax, OUT[m], OUTL[m], OUTV[m], plan, A)
