"""Curves of SPEC 4 evaluated by vm_core.curves."""
import math

import numpy as np
import pytest

from vm_core import curves, shipped
from vm_core.fibertypes import FiberType, GeneralParameters


@pytest.fixture(scope="module")
def feline():
    return shipped.open_untitled(shipped.FELINE)


def test_fl_peaks_at_one(feline):
    for ft in feline:
        L = np.linspace(0.5, 1.8, 1301)
        fl = curves.force_length(ft, L)
        assert fl[np.argmin(abs(L - 1))] == pytest.approx(1.0)
        assert np.nanmax(fl) == pytest.approx(1.0)


def test_fl_formula(feline):
    ft = feline["S"]
    L = 1.3
    expect = math.exp(-abs((L ** ft.FL_beta - 1) / ft.FL_omega) ** ft.FL_rho)
    assert float(curves.force_length(ft, L)) == pytest.approx(expect)


def test_fv_half_at_v05_and_one_at_rest(feline):
    for ft in feline:
        assert float(curves.force_velocity(ft, 0.0)) == pytest.approx(1.0)
        assert float(curves.force_velocity(ft, ft.v05)) == pytest.approx(0.5, abs=1e-3)
        assert float(curves.force_velocity(ft, ft.Vmax)) == pytest.approx(0.0, abs=1e-12)
        assert np.isnan(curves.force_velocity(ft, ft.Vmax * 1.1))


def test_fv_eccentric_formula(feline):
    ft = feline["F"]
    V, L = 0.7, 1.1
    expect = (ft.bV - (ft.aV0 + ft.aV1 * L + ft.aV2 * L * L) * V) / (ft.bV + V)
    assert float(curves.force_velocity(ft, V, L)) == pytest.approx(expect)


def test_af_half_near_f05(feline):
    for ft in feline:
        af = float(curves.activation_frequency_pps(ft, ft.f05, 1.0))
        assert 0.4 < af < 0.6
        assert float(curves.activation_frequency(ft, 0.0)) == 0.0


def test_af_formula_with_length(feline):
    ft = feline["SS"]
    f, L = 1.5, 0.9
    n = ft.nf0 + ft.nf1 * (1 / L - 1)
    expect = 1 - math.exp(-((f) / (ft.af * n)) ** n)
    assert float(curves.activation_frequency(ft, f, L)) == pytest.approx(expect)


def test_passive_and_tendon_formulae():
    g = GeneralParameters()
    L = 1.4
    pe1 = g.c1 * g.k1 * math.log(math.exp((L / 1.2 - g.Lr1) / g.k1) + 1)
    assert float(curves.passive_pe1(g, L, Lmax=1.2)) == pytest.approx(pe1)
    pe2 = min(0.0, g.c2 * (math.exp(g.k2 * (0.6 - g.Lr2)) - 1))
    assert float(curves.passive_pe2(g, 0.6)) == pytest.approx(pe2)
    assert float(curves.passive_pe2(g, 1.0)) == 0.0
    se = g.cT * g.kT * math.log(math.exp((1.0 - g.LrT) / g.kT) + 1)
    assert float(curves.tendon(g, 1.0)) == pytest.approx(se)
    assert float(curves.tendon(g, 1.0)) == pytest.approx(1.0, abs=0.01)   # F0 at L0T


def test_all_zero_fiber_type_gives_nan_not_error():
    ft = FiberType()
    assert np.isnan(curves.force_length(ft, [1.0])).all()
    assert np.isnan(curves.activation_frequency_pps(ft, [10.0])).all()
    assert curves.force_velocity(ft, [-1.0, 0.0, 1.0]).shape == (3,)


def test_ranges(feline):
    v = curves.velocity_range(feline)
    assert v.min() == pytest.approx(min(ft.Vmax for ft in feline)) and 0.0 in v
    f = curves.frequency_range(feline)
    assert f[0] == 0 and f[-1] == pytest.approx(4 * 34)
