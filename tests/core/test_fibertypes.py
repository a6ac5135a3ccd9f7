"""Fiber types: fields, derived V0.5, rescaling rules (SPEC 1.3), validation (SPEC 1.4)."""
import math

import pytest

import vm_core
from vm_core import shipped
from vm_core.errors import ValidationError
from vm_core.fibertypes import (FiberType, FiberTypeDatabase, GeneralParameters, NUMERIC_FIELDS,
                                default_fiber_type, rescaled_fl_omega)


@pytest.fixture
def feline():
    return shipped.open_untitled(shipped.FELINE)


@pytest.fixture
def human():
    return shipped.open_untitled(shipped.HUMAN)


def test_new_empty_fiber_type_matches_original():
    ft = default_fiber_type()
    assert ft.fmin == 0.5 and ft.fmax == 2
    assert all(getattr(ft, a) == 0 for a in NUMERIC_FIELDS if a not in ("fmin", "fmax"))


def test_general_defaults():
    g = GeneralParameters()
    assert (g.sarcomere_length, g.specific_tension, g.viscosity) == (2.4, 31.8, 0.01)
    assert (g.c1, g.k1, g.Lr1, g.c2, g.k2, g.Lr2) == (23, 0.046, 1.17, -0.02, -18.7, 0.79)
    assert (g.cT, g.kT, g.LrT) == (27.8, 0.0047, 0.964)


def test_shipped_values_unchanged(feline, human, reference_dir):
    assert feline == vm_core.load(reference_dir / "feline_fiber_types.mat")
    assert human == vm_core.load(reference_dir / "human_fiber_types.mat")
    assert feline["SS"].f05 == 8.5 and feline["F"].aS1 == 1.76 and feline["F"].Vmax == -14
    assert human.general.sarcomere_length == 2.7


def test_v05_is_derived_from_fv(feline):
    for ft in feline:
        assert ft.v05 == pytest.approx(ft.Vmax / (ft.cV0 + ft.cV1 + 2), rel=1e-12)
    ss = feline["SS"]
    ss.set("Vmax", -8.12)
    assert ss.v05 == pytest.approx(-8.12 / 7.88)
    ss.set("cV1", 1.0)
    assert ss.v05 == pytest.approx(-8.12 / 8.88)


def test_set_v05_scales_vmax_bv_ch0_ch3(feline):
    ss = feline["SS"]
    old = ss.to_dict()
    ss.set_v05(-1.0304568527918782)  # twice the shipped value
    r = -1.0304568527918782 / old["v05"]
    assert ss.Vmax == pytest.approx(old["Vmax"] * r)
    assert ss.bV == pytest.approx(old["bV"] * r)
    assert ss.ch0 == pytest.approx(old["ch0"] * r)
    assert ss.ch3 == pytest.approx(old["ch3"] * r)
    assert ss.f05 == old["f05"] and ss.Tf1 == old["Tf1"] and ss.ch1 == old["ch1"]


def test_set_v05_with_f05_scaling(feline):
    ss = feline["SS"]
    old = ss.to_dict()
    ss.set_v05(old["v05"] * 2, scale_f05=True)
    assert ss.f05 == pytest.approx(17.0)
    for t in ("Tf1", "Tf2", "Tf3", "Tf4"):
        assert getattr(ss, t) == pytest.approx(old[t] / 2)


def test_positive_v05_means_shortening_and_zero_refused(feline):
    ss = feline["SS"]
    ss.set_v05(5)
    assert ss.v05 == -5
    with pytest.raises(ValidationError, match="V0.5"):
        ss.set_v05(0)
    assert ss.v05 == -5


def test_set_v05_from_zero_only_stores():
    ft = default_fiber_type()
    ft.set_v05(-2)
    assert ft.v05 == -2 and ft.Vmax == 0 and ft.bV == 0


def test_f05_rescale_feline_ss_to_20_gives_feline_s(feline):
    ss, s = feline["SS"], feline["S"]
    ss.set_f05(20, scale="time-constants-and-v05")
    for a in ("Tf1", "Tf2", "Tf3", "Tf4", "Vmax", "bV", "v05"):
        assert getattr(ss, a) == pytest.approx(getattr(s, a), rel=1e-3), a


def test_f05_time_constants_only_is_default(feline):
    ss = feline["SS"]
    old = ss.to_dict()
    ss.set_f05(17)
    assert ss.f05 == 17
    assert ss.Tf1 == pytest.approx(old["Tf1"] / 2) and ss.Tf4 == pytest.approx(old["Tf4"] / 2)
    assert ss.Vmax == old["Vmax"] and ss.v05 == old["v05"]


def test_f05_none_changes_only_f05(feline):
    ss = feline["SS"]
    old = ss.to_dict()
    ss.set_f05(17, scale="none")
    new = ss.to_dict()
    assert new.pop("f05") == 17
    old.pop("f05")
    assert new == old


@pytest.mark.parametrize("bad", [0, -3, "abc", float("nan"), float("inf"), ""])
def test_f05_refuses_bad_values(feline, bad):
    ss = feline["SS"]
    before = ss.to_dict()
    with pytest.raises(ValidationError) as e:
        ss.set_f05(bad)
    assert "'SS'" in str(e.value) and "f0.5" in str(e.value)
    assert ss.to_dict() == before


def test_f05_from_zero_rescales_nothing():
    ft = default_fiber_type()
    ft.Tf1 = 10
    ft.set_f05(10)
    assert ft.f05 == 10 and ft.Tf1 == 10


def test_sarcomere_rescale_feline_to_human(feline, human):
    """Feline (2.4 um) rescaled to 2.7 um gives the human database's FL_omega and PE2."""
    feline.set_sarcomere_length(2.7)
    assert feline.general.sarcomere_length == 2.7
    assert feline.general.k2 == pytest.approx(human.general.k2, rel=1e-12)
    assert feline.general.Lr2 == pytest.approx(human.general.Lr2, rel=1e-7)
    assert feline.general.Lr1 == human.general.Lr1 and feline.general.k1 == human.general.k1
    for name in ("SS", "S", "F"):
        assert feline[name].FL_omega == pytest.approx(human[name].FL_omega, rel=1e-12)
        assert feline[name].FL_beta == human[name].FL_beta
        assert feline[name].FL_rho == human[name].FL_rho


def test_sarcomere_without_rescale(feline):
    om = [f.FL_omega for f in feline]
    feline.set_sarcomere_length(2.2, rescale=False)
    assert [f.FL_omega for f in feline] == om and feline.general.k2 == -18.7


def test_fl_omega_zero_stays_zero():
    assert rescaled_fl_omega(0.0, 2.3, 1.62, 2.4, 2.7) == 0.0


def test_fl_rescale_formula_by_hand():
    omega, beta, rho = 1.26, 2.3, 1.62
    t = (-math.log(0.9)) ** (1 / rho)
    L1, L2 = (1 - omega * t) ** (1 / beta), (1 + omega * t) ** (1 / beta)
    thin = lambda sl: 0.5 * (sl - 0.1 - 0.085)
    la = lambda sl: 2 * thin(sl) + 0.1 - 0.1 / 0.28
    ld = lambda sl: 2 * thin(sl) + 0.27 + 0.1 / 1.6
    dL1 = la(2.2) / 2.2 - la(2.4) / 2.4
    dL2 = ld(2.2) / 2.2 - ld(2.4) / 2.4
    want = omega + 0.5 * (-beta * L2 ** (beta - 1) / t * dL1 + beta * L1 ** (beta - 1) / t * dL2)
    assert rescaled_fl_omega(omega, beta, rho, 2.4, 2.2) == pytest.approx(want, rel=1e-14)


@pytest.mark.parametrize("field", NUMERIC_FIELDS)
@pytest.mark.parametrize("bad", ["text", float("nan"), float("inf"), float("-inf")])
def test_every_field_refuses_non_numbers(feline, field, bad):
    ft = feline["F"]
    before = ft.to_dict()
    with pytest.raises(ValidationError) as e:
        ft.set(field, bad)
    assert "'F'" in str(e.value)
    assert ft.to_dict() == before


@pytest.mark.parametrize("field,bad", [("f05", 0), ("f05", -1), ("fmin", -0.1), ("fmin", 2), ("fmax", 0.5),
                                       ("fmax", 0.1)])
def test_entry_ranges(feline, field, bad):
    ft = feline["S"]
    with pytest.raises(ValidationError):
        ft.set(field, bad)


@pytest.mark.parametrize("field,bad", [("sarcomere_length", 0), ("specific_tension", -1), ("k1", 0),
                                       ("kT", 0), ("cT", -2), ("viscosity", -0.01), ("c1", "x")])
def test_general_entry_rules(feline, field, bad):
    before = feline.general.to_dict()
    with pytest.raises(ValidationError):
        feline.general.set(field, bad)
    assert feline.general.to_dict() == before


def test_negative_sarcomere_length_refused_by_rescale(feline):
    with pytest.raises(ValidationError):
        feline.set_sarcomere_length(-2)
    assert feline.general.sarcomere_length == 2.4


@pytest.mark.parametrize("field,bad,rule", [
    ("FL_omega", 0, "> 0"), ("FL_beta", -1, "> 0"), ("FL_rho", 0, "> 0"), ("Vmax", 1, "< 0"),
    ("bV", 0, "> 0"), ("af", 0, "> 0"), ("nf0", 0, "> 0"), ("Tf1", 0, "> 0"), ("Tf3", 0, "> 0"),
    ("Tf4", -1, ">= 0"), ("TL", 0, "> 0")])
def test_build_tier_validation_names_type_field_value_rule(feline, field, bad, rule):
    ft = feline["F"]
    setattr(ft, field, bad)
    with pytest.raises(ValidationError) as e:
        ft.check_for_model()
    msg = str(e.value)
    assert "'F'" in msg and field in msg and rule in msg and repr(float(bad))[:1] in msg


def test_sag_and_yield_rules(feline):
    f = feline["F"]  # has sag
    f.TS = 0
    with pytest.raises(ValidationError, match="TS"):
        f.check_for_model()
    s = feline["S"]  # has yield
    s.VY = 0
    with pytest.raises(ValidationError, match="VY"):
        s.check_for_model()
    s.VY, s.TY = 0.1, 0
    with pytest.raises(ValidationError, match="TY"):
        s.check_for_model()
    s.cY = 0  # no yield: VY, TY are placeholders
    s.check_for_model()


def test_all_zero_type_kept_but_refused_for_model():
    db = FiberTypeDatabase([FiberType(name="Z")])
    with pytest.raises(ValidationError):
        db["Z"].check_for_model()


def test_add_fiber_type_copies_under_unique_name(feline):
    ft = feline.add_copy(1)
    assert ft.name == "S (2)" and ft.Vmax == feline["S"].Vmax and len(feline) == 4
    assert feline.add_copy(1).name == "S (3)"
    ft.check_for_model()


def test_duplicate_names_refused_on_save(feline, tmp_path):
    feline.fiber_types[1].name = "SS"
    with pytest.raises(ValidationError, match="unique"):
        feline.save(tmp_path / "x.json")
    assert not (tmp_path / "x.json").exists()


def test_blank_name_columns_dropped_on_save(feline, tmp_path):
    feline.fiber_types[0].name = ""
    feline.save(tmp_path / "x.json")
    assert vm_core.load(tmp_path / "x.json").names() == ["S", "F"]


def test_ranked_names_ties_keep_database_order(feline):
    feline["F"].recruitment_rank = 1
    assert feline.ranked_names() == ["SS", "F", "S"]


def test_repr_shows_important_values(feline):
    r = repr(feline["S"])
    assert "'S'" in r and "f05=20" in r
    assert "sarcomere_length=2.4" in repr(feline)
