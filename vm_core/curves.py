"""Steady-state curves of the model (SPEC 4), for plots and checks.

Qt-free and vectorised with numpy.  Every function takes a fiber type (or
the general parameters) and an array of abscissae and returns an array of
the same shape, in units of F0 unless marked.  Inputs that make a curve
undefined (a coefficient 0 where it divides, a negative base under a
non-integer power) give NaN there rather than an exception, so that a plot
of a half-typed fiber type simply leaves a gap.
"""
from __future__ import annotations

import numpy as np

from .fibertypes import FiberType, GeneralParameters


def _arr(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


def force_length(ft: FiberType, L) -> np.ndarray:
    """Active force-length FL = exp(-|(L^beta - 1)/omega|^rho).

    Parameters
    ----------
    ft : FiberType
    L : array_like, L0
        Fascicle length.
    """
    L = _arr(L)
    with np.errstate(all="ignore"):
        if ft.FL_omega == 0:
            return np.full_like(L, np.nan)
        out = np.exp(-np.abs((np.power(L, ft.FL_beta) - 1.0) / ft.FL_omega) ** ft.FL_rho)
    return out


def force_velocity(ft: FiberType, V, L=1.0) -> np.ndarray:
    """Force-velocity FV at length *L*: concentric for V <= 0, eccentric above.

    Parameters
    ----------
    ft : FiberType
    V : array_like, L0/s
        Fascicle velocity (negative = shortening).
    L : float, L0
        Fascicle length.

    Returns
    -------
    ndarray
        FV; NaN where the denominator vanishes or V < Vmax (beyond the
        maximal shortening velocity the curve is not defined).
    """
    V = _arr(V)
    with np.errstate(all="ignore"):
        conc = (ft.Vmax - V) / (ft.Vmax + (ft.cV0 + ft.cV1 * L) * V)
        ecc = (ft.bV - (ft.aV0 + ft.aV1 * L + ft.aV2 * L * L) * V) / (ft.bV + V)
        out = np.where(V <= 0, conc, ecc)
        out = np.where(np.isfinite(out), out, np.nan)
        if ft.Vmax < 0:
            out = np.where(V < ft.Vmax, np.nan, out)
    return out


def nf(ft: FiberType, L=1.0):
    """Activation-frequency exponent nf = nf0 + nf1 (1/L - 1)."""
    with np.errstate(all="ignore"):
        return ft.nf0 + ft.nf1 * (1.0 / _arr(L) - 1.0)


def activation_frequency(ft: FiberType, f, L=1.0, S=1.0, Y=1.0) -> np.ndarray:
    """Steady activation-frequency Af = 1 - exp(-((Y S f) / (af nf))^nf).

    Parameters
    ----------
    ft : FiberType
    f : array_like, f0.5 units
        Effective firing frequency relative to the fiber type's f0.5
        (multiply pps by 1/f0.5).
    L : float, L0
        Length entering nf (Leff in the Brown & Cheng model).
    S, Y : float
        Sag and yield factors (1 without sag / yield).
    """
    f = _arr(f)
    n = float(nf(ft, L))
    with np.errstate(all="ignore"):
        if ft.af == 0 or n == 0:
            return np.full_like(f, np.nan)
        base = (Y * S * f) / (ft.af * n)
        out = 1.0 - np.exp(-np.power(np.maximum(base, 0.0), n))
        out = np.where(np.isfinite(out), out, np.nan)
    return out


def activation_frequency_pps(ft: FiberType, f_pps, L=1.0) -> np.ndarray:
    """Af against firing rate in pps (f / f0.5 into :func:`activation_frequency`)."""
    if ft.f05 <= 0:
        return np.full_like(_arr(f_pps), np.nan)
    return activation_frequency(ft, _arr(f_pps) / ft.f05, L)


def passive_pe1(g: GeneralParameters, L, Lmax=1.0, V=0.0) -> np.ndarray:
    """Parallel elastic PE1 = c1 k1 ln(exp((L/Lmax - Lr1)/k1) + 1) + eta V.

    Parameters
    ----------
    g : GeneralParameters
    L : array_like, L0
    Lmax : float, L0
        The muscle's maximal fascicle length (a muscle property; the
        fiber-type editor plots with a chosen value).
    V : float, L0/s
    """
    L = _arr(L)
    with np.errstate(all="ignore"):
        if g.k1 == 0 or Lmax == 0:
            return np.full_like(L, np.nan)
        x = (L / Lmax - g.Lr1) / g.k1
        return g.c1 * g.k1 * np.logaddexp(x, 0.0) + g.viscosity * V


def passive_pe2(g: GeneralParameters, L) -> np.ndarray:
    """Thick-filament compression PE2 = min(0, c2 (exp(k2 (L - Lr2)) - 1))."""
    L = _arr(L)
    with np.errstate(all="ignore"):
        out = np.minimum(0.0, g.c2 * (np.exp(g.k2 * (L - g.Lr2)) - 1.0))
    return out


def tendon(g: GeneralParameters, Lse) -> np.ndarray:
    """Series elastic force Fse = cT kT ln(exp((Lse - LrT)/kT) + 1).

    Parameters
    ----------
    g : GeneralParameters
    Lse : array_like, L0T
        Tendon length relative to its length at F0.
    """
    Lse = _arr(Lse)
    with np.errstate(all="ignore"):
        if g.kT == 0:
            return np.full_like(Lse, np.nan)
        return g.cT * g.kT * np.logaddexp((Lse - g.LrT) / g.kT, 0.0)


def velocity_range(fiber_types, eccentric_fraction: float = 0.5, n: int = 241) -> np.ndarray:
    """Velocities (L0/s) from the most negative Vmax up to a fraction of it
    on the lengthening side; a default of -10..5 when no Vmax is negative."""
    vmaxes = [ft.Vmax for ft in fiber_types if np.isfinite(ft.Vmax) and ft.Vmax < 0]
    vmin = min(vmaxes) if vmaxes else -10.0
    v = np.linspace(vmin, -eccentric_fraction * vmin, n)
    return np.union1d(v, [0.0])


def frequency_range(fiber_types, upto: float = 4.0, n: int = 241) -> np.ndarray:
    """Firing rates (pps) from 0 to *upto* times the largest f0.5."""
    f05 = [ft.f05 for ft in fiber_types if np.isfinite(ft.f05) and ft.f05 > 0]
    top = upto * (max(f05) if f05 else 20.0)
    return np.linspace(0.0, top, n)
