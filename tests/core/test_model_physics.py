"""Steady states against independent solves; Brown & Cheng vs Natural Discrete;
the manual's Appendix E ratios and Appendix F numbers."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vm_core.model import build_model
from vm_core.model.spec import derived_values

from .model_fixtures import STRATS, appendix_e_db, appendix_f_db, sample_db


# ---------------------------------------------------------------------------
# an independent steady-state solve (SPEC 3, 4 with V = 0, filters at rest)
# ---------------------------------------------------------------------------
def steady_force(spec, lmt_cm, U, fstim=0.0):
    g, m = spec.general, spec.muscle
    pcsa, f0, lmax = derived_values(m["mass"], m["L0"], m["L0T"], m["Lpath"], g)
    sp = lambda x: np.logaddexp(0.0, x)  # noqa: E731
    fse = lambda L: g["cT"] * g["kT"] * sp(((lmt_cm - m["L0"] * L) / m["L0T"] - g["LrT"]) / g["kT"])  # noqa
    fpe1 = lambda L: g["c1"] * g["k1"] * sp((L / lmax - g["Lr1"]) / g["k1"])  # noqa: E731
    fpe2 = lambda L: min(0.0, g["c2"] * (math.exp(g["k2"] * (L - g["Lr2"])) - 1.0))  # noqa

    def fl(t, L):
        return math.exp(-abs((L ** t["FL_beta"] - 1.0) / t["FL_omega"]) ** t["FL_rho"])

    def af(t, f, S, L):
        nf = t["nf0"] + t["nf1"] * (1.0 / L - 1.0)
        return 0.0 if f <= 0 else 1.0 - math.exp(-((S * f) / (t["af"] * nf)) ** nf)

    def env(t, thr):
        return 0.0 if U < thr or thr >= 1 else t["fmin"] + (t["fmax"] - t["fmin"]) * (U - thr) / (1 - thr)

    def sag(t, on):
        if t["aS1"] == t["aS2"]:
            return 1.0
        return t["aS2"] if on else t["aS1"]

    def fce(L):
        types = spec.types
        if spec.strategy in ("natural-discrete-bc", "natural-discrete"):
            # thresholds from cumulative PCSA, computed here again
            tot, cum = 0.0, 0.0
            for ti, p in zip(spec.unit_type, spec.unit_pcsa):
                t = types[ti]
                cum += p
                fe = env(t, max(0.001, m["Ur"] * cum))
                tot += (fpe2(L) + fl(t, L)) * af(t, fe, sag(t, fe >= 0.1), L) * p
            return max(0.0, fpe1(L) + tot)
        if spec.strategy == "natural-continuous":
            thr, c = [], 0.0
            for t in types:
                thr.append(0.001 if not thr else max(0.001, m["Ur"] * c))
                c += t["fraction"]
            D = sum(U - u for u in thr if U >= u) or 1.0
            tot = 0.0
            for t, u in zip(types, thr):
                if U >= u:
                    fe = env(t, u)
                    tot += (U - u) / D * af(t, fe, sag(t, fe >= 0.1), L) * (fpe2(L) + fl(t, L))
            return max(0.0, fpe1(L) + U * tot)
        a = 0.0
        b = fpe1(L)
        for t in types:
            fe = fstim / t["f05"]
            A = af(t, fe, sag(t, fe > 0.1), L)
            a += U * t["fraction"] * A * fl(t, L)
            b += t["fraction"] * A * fpe2(L)
        return max(0.0, a + max(0.0, b))

    L = brentq(lambda L: fse(L) - fce(L), 0.6, 1.6, xtol=1e-14)
    return fse(L)


@pytest.mark.parametrize("strategy", STRATS)
@pytest.mark.parametrize("U", [0.3, 0.85])
def test_steady_isometric_matches_independent_solve(strategy, U):
    mdb = sample_db()
    model = build_model(mdb, "Song App E", recruitment=strategy)
    lmt = 0.17
    T = 6.0 if strategy == "natural-discrete-bc" else 2.5
    t = np.arange(0.0, T + 1e-9, 1e-3)
    u = np.clip(t / 0.1, 0, 1) * U
    r = model.simulate(t, np.full_like(t, lmt), u, np.full_like(t, 30.0))
    want = steady_force(model.spec, lmt * 100, U, 30.0)
    if strategy == "natural-discrete-bc":
        # the effective length settles by a cubic law (SPEC 5): closing in
        err = np.abs(r.force_f0 - want)
        assert err[-1] < 3e-3 and err[-1] < 0.8 * err[int(len(t) / 2)], (r.force_f0[-1], want)
    else:
        assert abs(r.force_f0[-1] - want) < 2e-5, (r.force_f0[-1], want)
    assert abs(r.fascicle_velocity[-1]) < 1e-3


def _length_step_runs():
    mdb = sample_db()
    t = np.arange(0.0, 8.0 + 1e-9, 1e-3)
    u = np.clip((t - 0.1) / 0.2, 0, 1) * 0.6
    lmt = np.where(t < 1.0, 0.17, 0.17 + 0.01 * np.clip((t - 1.0) / 0.02, 0, 1))
    out = {}
    for s in ("natural-discrete-bc", "natural-discrete"):
        out[s] = build_model(mdb, "Song App E", recruitment=s).simulate(t, lmt, u)
    return t, out


def test_brown_cheng_differs_after_length_step_then_converges():
    t, out = _length_step_runs()
    bc, nd = out["natural-discrete-bc"].force_f0, out["natural-discrete"].force_f0
    after = (t > 1.02) & (t < 1.3)
    assert np.max(np.abs(bc[after] - nd[after])) > 2e-3
    assert abs(bc[-1] - nd[-1]) < 2e-3


def _steady(mdb, strategy, U, lmt=0.16, T=1.5):
    model = build_model(mdb, "AppE" if "AppE" in [m.name for m in mdb.muscles] else "AppF",
                        recruitment=strategy)
    t = np.arange(0.0, T + 1e-9, 1e-3)
    u = np.clip(t / 0.1, 0, 1) * U
    return model.simulate(t, np.full_like(t, lmt), u).force[-1]


@pytest.mark.parametrize("U,ratio", [(0.25, 0.72), (0.5, 0.72), (0.75, 0.93), (1.0, 1.0)])
def test_appendix_e_discrete_over_continuous(U, ratio):
    mdb = appendix_e_db(30)
    nd = _steady(mdb, "natural-discrete", U)
    nc = _steady(mdb, "natural-continuous", U)
    assert abs(nd / nc - ratio) < 0.03, nd / nc


def test_appendix_f_numbers():
    mdb = appendix_f_db()
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    u = np.interp(t, [0, 0.5, 1.5, 1.52, 2.0], [0, 0, 1, 0, 0])
    lmt = np.full_like(t, 0.333)
    bc = build_model(mdb, "AppF", recruitment="natural-discrete-bc").simulate(t, lmt, u)
    fes = build_model(mdb, "AppF", recruitment="intramuscular-fes").simulate(
        t, lmt, u, np.full_like(t, 20.0))
    k = int(np.searchsorted(t, 0.5))
    assert abs(bc.force[k] / 45.0 - 1) < 0.06, bc.force[k]
    assert abs(fes.force[k] / 45.0 - 1) < 0.06, fes.force[k]
    assert abs(bc.force.max() / 955.0 - 1) < 0.06, bc.force.max()
    assert abs(fes.force.max() / 645.0 - 1) < 0.06, fes.force.max()
