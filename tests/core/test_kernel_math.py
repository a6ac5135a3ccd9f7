"""The fast scheme's own exp (vm_internal.h: vm_exp) against exp to 40 digits,
over the ranges the units pass uses it on: decays exp(-tau/T) (arguments
0 .. -1000), Af = 1 - exp(-x^nf) (x^nf = exp(nf ln x), arguments -700 .. 700,
then exp(-q) for q up to 1e300) and the limits where it hands over to libm."""
import math
import os
import subprocess
from decimal import Decimal, getcontext
from pathlib import Path

import numpy as np
import pytest

from vm_core.model import fmu as F

CSRC = Path(F.__file__).resolve().parent / "csrc"
CC = F.find_compiler()
pytestmark = pytest.mark.skipif(CC is None or os.name == "nt",
                                reason="needs a C compiler (cc/gcc/clang)")

PROGRAM = r"""
#include <stdio.h>
#include "vm_internal.h"
int main(void)
{
    double x, y;
    while (fread(&x, sizeof x, 1, stdin) == 1) {
        y = vm_exp(x);
        fwrite(&y, sizeof y, 1, stdout);
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def vm_exp(tmp_path_factory):
    d = tmp_path_factory.mktemp("vmexp")
    (d / "t.c").write_text(PROGRAM)
    exe = d / "t"
    # the kernel's own flags (setup.py)
    subprocess.run([CC, "-std=c99", "-O3", "-fno-math-errno", "-Wall", "-Werror",
                    f"-I{CSRC}", str(d / "t.c"), "-o", str(exe), "-lm"], check=True,
                   capture_output=True)

    def run(xs):
        xs = np.ascontiguousarray(xs, dtype="<f8")
        out = subprocess.run([str(exe)], input=xs.tobytes(), capture_output=True, check=True)
        return np.frombuffer(out.stdout, dtype="<f8")
    return run


def ulp_errors(xs, ys):
    """|y - exp(x)| in units of the last place of the correctly rounded exp(x)."""
    getcontext().prec = 40
    errs = []
    for x, y in zip(xs, ys):
        ref = Decimal(float(x)).exp()
        r = float(ref)
        assert math.isfinite(r) and r >= 2.2250738585072014e-308    # normal range only
        errs.append(float(abs(Decimal(float(y)) - ref) / Decimal(math.ulp(r))))
    return np.array(errs)


@pytest.mark.parametrize("lo, hi", [(-1.0, 1.0), (-0.02, 0.0), (-40.0, 0.0),
                                    (-707.9, 707.9), (-1e-8, 1e-8)])
def test_vm_exp_within_1_5_ulp(vm_exp, lo, hi):
    rng = np.random.default_rng(7)
    xs = rng.uniform(lo, hi, 2000)
    err = ulp_errors(xs, vm_exp(xs))
    assert err.max() < 1.5, f"[{lo}, {hi}]: max error {err.max():.3f} ulp"
    assert np.mean(err) < 0.6


def test_vm_exp_limits_and_special_values(vm_exp):
    xs = np.array([0.0, -0.0, 708.0, -708.0, 709.78, 709.79, 710.0, -745.0, -745.2, -746.0,
                   -1000.0, -1e300, 1e300, np.inf, -np.inf, np.nan])
    ys = vm_exp(xs)

    def libm(x):
        try:
            return math.exp(x)
        except OverflowError:
            return math.inf
    np.testing.assert_array_equal(ys, [libm(x) for x in xs])   # libm's exp from |x| >= 708 on
    assert ys[0] == 1.0 and ys[1] == 1.0
