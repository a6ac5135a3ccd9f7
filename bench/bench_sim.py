"""Simulator speed figures (SPEC / issue 3). Run: python bench/bench_sim.py

A 2-fiber-type muscle (the manual's Appendix E muscle: human S 60 %, F 40 %,
30 units each), 2 s simulated at 1 ms input rows, each fast figure beside the
reference mode run in the same process.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from benchutil import ROOT, best  # noqa: E402  (puts the repository on sys.path)

from tests.core.model_fixtures import appendix_e_db  # noqa: E402
from vm_core.model import build_model, simulate_batch  # noqa: E402


def main():
    mdb = appendix_e_db(30)
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    u = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * t)
    lmt = np.full_like(t, 0.16)
    print(f"muscle: 2 fiber types x 30 units, {len(t) - 1} input rows of 1 ms, 2 s simulated")
    print(f"{'strategy':22s} {'fast (ms)':>10s} {'reference (s)':>14s} {'ratio':>8s}")
    fig = {}
    for s in ("natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes"):
        m = build_model(mdb, "AppE", recruitment=s)
        f = np.full_like(t, 20.0)
        m.simulate(t, lmt, u, f)    # compile / load the cache
        tf = best(lambda: m.simulate(t, lmt, u, f))
        r = build_model(mdb, "AppE", recruitment=s, mode="reference")
        t0 = time.perf_counter()
        r.simulate(t, lmt, u, f)
        tr = time.perf_counter() - t0
        fig[s] = (tf, tr)
        print(f"{s:22s} {tf * 1e3:10.2f} {tr:14.2f} {tr / tf:8.0f}x")
    # step loop from Python
    for s in ("natural-discrete", "natural-continuous"):
        m = build_model(mdb, "AppE", recruitment=s)
        m.reset(0.16)
        m.step(1e-3, 0.16, 0.5)
        n = 2000
        t0 = time.perf_counter()
        for k in range(n):
            m.step(1e-3, 0.16, u[k])
        ts = (time.perf_counter() - t0) / n
        print(f"step(dt=1 ms) from Python, {s}: {ts * 1e6:.1f} us per call")
    # batch
    nc = build_model(mdb, "AppE", recruitment="natural-continuous")
    ms = [nc] * 1000
    simulate_batch(ms[:2], t, lmt, u)
    tb = best(lambda: simulate_batch(ms, t, lmt, u), 3)
    print(f"batch: 1000 natural-continuous muscles x 2 s: {tb:.2f} s "
          f"({os.cpu_count()} cores)")
    nd = build_model(mdb, "AppE", recruitment="natural-discrete")
    ms = [nd] * 40
    simulate_batch(ms[:2], t, lmt, u, threads=1)
    t1 = best(lambda: simulate_batch(ms, t, lmt, u, threads=1), 3)
    t2 = best(lambda: simulate_batch(ms, t, lmt, u, threads=2), 3)
    print(f"batch natural-discrete, 40 muscles: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s, "
          f"speed-up {t1 / t2:.2f}x")
    # fresh process, compilation cached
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
    print(f"fresh process to first result (cached compilation): {wall:.2f} s wall "
          f"({out.stdout.strip() or out.stderr.strip()[-200:]} s inside Python)")


if __name__ == "__main__":
    main()
