"""Fast vs reference mode in the corner of SPEC 1.5's accuracy envelope where
the fast mode missed 1e-3 F0 until the ringing regime (issue 9): rattles.

Natural Discrete (or --strategy), L0 15-50 cm, tendon 1-2 % of L0, 5-100 g;
U held at 0.5-1, stepped down to 0-0.5 at 0.1-0.2 s, then a length ramp at
2-4 L0/s 10-100 ms later flings the fascicle off the taut tendon and it
rattles on it. The random surveys (accuracy_survey.py) seldom draw this
corner.

Example: python bench/rattle_corner.py --out /tmp/corner.jsonl -n 120 --seed 11
(one line per example; the table at the end counts the impacts after the
ramp).
"""
import argparse
import json
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from tests.core import test_accuracy_envelope as T  # noqa: E402
from tests.core.test_accuracy_envelope import Case  # noqa: E402
from vm_core import shipped  # noqa: E402

TOL = 1e-3


def draw(rng):
    L0 = rng.uniform(15.0, 50.0)
    tr = rng.uniform(0.01, 0.02)
    mass = float(np.exp(rng.uniform(np.log(5.0), np.log(100.0))))
    t_step = rng.uniform(0.1, 0.2)
    t_on = t_step + rng.uniform(0.01, 0.1)
    hi, lo = rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.5)
    start = tr * L0 + rng.uniform(0.62, 0.75) * L0
    return Case(db=shipped.HUMAN,
                types={"F": (0.47, 1), "SS": (0.30, int(rng.integers(1, 50))),
                       "S": (0.23, int(rng.integers(1, 50)))},
                mass=mass, L0=L0, tendon_ratio=tr, lmax=1.26, Ur=0.42, dt=0.0005,
                duration=t_on + 0.15,
                length={"kind": "ramp", "start": start, "end": start + 0.1 * L0,
                        "speed": rng.uniform(2.0, 4.0) * L0, "t_on": t_on},
                activation=[hi, (t_step, 0.0, lo)], frequency=[])


def impacts(force_f0, t, t0):
    """Times the tendon, slack (force < 1e-4 F0), is caught up again (> 1e-2) after t0."""
    slack, n = False, 0
    for f in force_f0[t >= t0]:
        if not slack and f < T.SLACK:
            slack = True
        elif slack and f > T.TAUT:
            slack, n = False, n + 1
    return n


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="JSONL file (appended to)")
    p.add_argument("-n", "--examples", type=int, default=120, help="examples (120)")
    p.add_argument("--seed", type=int, default=11, help="seed (11)")
    p.add_argument("--strategy", default="natural-discrete", choices=T.STRATS,
                   help="recruitment strategy (natural-discrete); FES at 30 pps")
    a = p.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    rows = []
    with open(a.out, "a") as fh:
        for k in range(a.examples):
            case = draw(rng)
            m = T.build(case, a.strategy)
            t, lmt, u, _ = T.inputs(case)
            fr = np.full_like(t, 30.0) if a.strategy == "intramuscular-fes" else None
            c0 = time.process_time()
            fast = m.simulate(t, lmt, u, fr, mode="fast").force_f0
            c1 = time.process_time()
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                ref = m.simulate(t, lmt, u, fr, mode="reference").force_f0
            err = float(np.max(np.abs(fast - ref)))
            n = impacts(ref, t, case.length["t_on"])
            rows.append((err, n))
            fh.write(json.dumps(dict(case=repr(case), err=err, impacts=n, fast_cpu=c1 - c0,
                                     ref_cpu=time.process_time() - c1, seed=a.seed, seq=k,
                                     strategy=a.strategy,
                                     warnings=[str(w.message) for w in caught])) + "\n")
            fh.flush()
            print(f"{k:4d}  err {err:.2e}  impacts after the ramp {n}", flush=True)
    print(f"{'impacts':>8s} {'examples':>8s} {'>1e-3':>6s} {'max err':>9s}")
    for lo, hi in ((0, 0), (1, 2), (3, 5), (6, 10 ** 9)):
        sel = [e for e, n in rows if lo <= n <= hi]
        label = f"{lo}+" if hi > 10 ** 6 else (f"{lo}" if lo == hi else f"{lo}-{hi}")
        print(f"{label:>8s} {len(sel):8d} {sum(e > TOL for e in sel):6d} "
              f"{max(sel, default=float('nan')):9.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
