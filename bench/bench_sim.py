"""Simulator speed figures (issue 9). Run: python bench/bench_sim.py [options]

A 2-fiber-type muscle (the manual's Appendix E muscle: human S 60 %, F 40 %,
30 units each), 2 s simulated at 1 ms input rows. Each fast-mode figure is
printed beside the reference mode run in the same process (a ratio).
(Until the numba kernel was deleted, this script also ran it beside the C
kernel: see git history and the README for those ratios.)

--first-result VENV   time `VENV/bin/virtual-muscle simulate` of the Appendix E
                      muscle (Natural Discrete, 2 s at 1 ms) in a fresh process,
                      three times; VENV is a new virtual environment with the
                      package installed (python3 -m venv VENV && VENV/bin/pip
                      install .). The first run is the "first result".
--no-reference        skip the (slow) reference runs
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchutil import ROOT, best  # noqa: E402  (puts the repository on sys.path)


def best_cpu(fn, repeat=7):
    """The shortest of *repeat* CPU times (this process) of fn(), in s: on a
    machine shared with other jobs, steadier than wall time."""
    ts = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        ts.append(time.process_time() - t0)
    return min(ts)

from tests.core.model_fixtures import appendix_e_db  # noqa: E402
from vm_core.model import build_model, simulate_batch  # noqa: E402

STRATS = ("natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes")

def first_result(venv):
    """Wall time of `virtual-muscle simulate` in a fresh process of *venv*."""
    exe = Path(venv) / ("Scripts" if os.name == "nt" else "bin") / "virtual-muscle"
    with tempfile.TemporaryDirectory(prefix="vm-bench-") as d:
        db = Path(d) / "appe.json"
        appendix_e_db(30).save(db)
        t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
        u = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * t)
        rows = "\n".join(f"{a:.4f},0.16,{b:.6f}" for a, b in zip(t, u))
        inp = Path(d) / "in.csv"
        inp.write_text("time,length,activation\n" + rows + "\n")
        walls = []
        cpus = []
        for _ in range(3):
            r0 = _child_cpu()
            t0 = time.perf_counter()
            out = subprocess.run([str(exe), "simulate", str(db), "--muscle", "AppE", "--input",
                                  str(inp), "--output", str(Path(d) / "out.csv"),
                                  "--recruitment", "natural-discrete"],
                                 capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
            cpus.append(_child_cpu() - r0)
            if out.returncode != 0:
                print("first result: failed:", out.stderr.strip()[-300:])
                return
    print(f"first result in a fresh install ({venv}): `virtual-muscle simulate`, 2 s of "
          f"the Appendix E muscle, Natural Discrete: {walls[0]:.2f} s wall, process start "
          f"included (then {walls[1]:.2f}, {walls[2]:.2f} s; CPU of the process "
          + ", ".join(f"{c:.2f}" for c in cpus) + " s)")


def _child_cpu():
    try:
        import resource
    except ImportError:      # Windows
        return 0.0
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--first-result", metavar="VENV")
    ap.add_argument("--no-reference", action="store_true")
    args = ap.parse_args()
    mdb = appendix_e_db(30)
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    u = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * t)
    lmt = np.full_like(t, 0.16)
    f = np.full_like(t, 20.0)
    print(f"muscle: 2 fiber types x 30 units, {len(t) - 1} input rows of 1 ms, 2 s simulated")
    if hasattr(os, "getloadavg"):
        print("load average at start: %.1f %.1f %.1f" % os.getloadavg())
    print("fast: best wall time of 7 [best CPU time of 7]; reference: one run")
    print(f"{'strategy':22s} {'fast (ms)':>16s} {'reference (s)':>14s} {'ratio':>8s}")
    for s in STRATS:
        m = build_model(mdb, "AppE", recruitment=s)
        m.simulate(t, lmt, u, f)
        tf = best(lambda: m.simulate(t, lmt, u, f), 7)
        cf = best_cpu(lambda: m.simulate(t, lmt, u, f))
        line = f"{s:22s} {tf * 1e3:7.2f} [{cf * 1e3:6.2f}]"
        if args.no_reference:
            line += f" {'-':>14s} {'-':>8s}"
        else:
            r = build_model(mdb, "AppE", recruitment=s, mode="reference")
            t0 = time.perf_counter()
            r.simulate(t, lmt, u, f)
            tr = time.perf_counter() - t0
            line += f" {tr:14.2f} {tr / tf:7.0f}x"
        print(line)
    # step loop from Python
    for s in ("natural-discrete", "natural-continuous"):
        m = build_model(mdb, "AppE", recruitment=s)

        def loop(n=2000):
            m.reset(0.16)
            step = m.step
            for k in range(1, n + 1):
                step(1e-3, 0.16, u[k])
        loop()
        ts = best(loop, 5) / 2000
        cs = best_cpu(loop, 5) / 2000
        line = f"step(dt=1 ms) from Python, {s}: {ts * 1e6:.2f} us per call [CPU {cs * 1e6:.2f}]"
        print(line)
    # batch
    nc = build_model(mdb, "AppE", recruitment="natural-continuous")
    ms = [nc] * 1000
    simulate_batch(ms[:2], t, lmt, u)
    tb = best(lambda: simulate_batch(ms, t, lmt, u), 3)
    cb = best_cpu(lambda: simulate_batch(ms, t, lmt, u), 3)
    print(f"batch: 1000 natural-continuous muscles x 2 s: {tb:.2f} s wall, {cb:.2f} s CPU "
          f"over all threads ({os.cpu_count()} cores)")
    nd = build_model(mdb, "AppE", recruitment="natural-discrete")
    ms = [nd] * 40
    t1 = best(lambda: simulate_batch(ms, t, lmt, u, threads=1), 3)
    t2 = best(lambda: simulate_batch(ms, t, lmt, u, threads=2), 3)
    print(f"batch natural-discrete, 40 muscles: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s, "
          f"speed-up {t1 / t2:.2f}x")
    # a fresh process of this checkout (its in-place build)
    code = ("import time; t0 = time.perf_counter(); import sys; sys.path.insert(0, %r);"
            "import numpy as np; from tests.core.model_fixtures import appendix_e_db;"
            "from vm_core.model import build_model;"
            "m = build_model(appendix_e_db(30), 'AppE', recruitment='natural-discrete');"
            "t = np.arange(0, 2.001, 1e-3);"
            "m.simulate(t, np.full_like(t, 0.16), np.full_like(t, 0.5));"
            "print(time.perf_counter() - t0)") % str(ROOT)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    print(f"fresh process of this checkout to first result: {wall:.2f} s wall "
          f"({out.stdout.strip() or out.stderr.strip()[-200:]} s inside Python)")
    if args.first_result:
        first_result(args.first_result)


if __name__ == "__main__":
    main()
