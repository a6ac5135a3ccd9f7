"""Survey of fast vs reference mode over SPEC 1.5's accuracy envelope (issue 9).

Usage:  nice -n 10 python bench/accuracy_survey.py --out survey.jsonl [-j 2] [-n 200]
        python bench/accuracy_survey.py --out survey.jsonl --summary   (summary only)

It draws examples from the SAME hypothesis strategy as the long profile of
tests/core/test_accuracy_envelope.py (``cases(strategy, 50)``, random, i.e.
``VM_LONG_ACCURACY=1``), runs each in both modes and appends one JSON line per
example to --out: strategy, the case's repr, max |fast - reference| (F0) and
its time, whether the reference force shows a slack-tendon impact
(``slack_impact``), the CPU time of each mode, the state size, the reference
solvers used (BDF / LSODA / Radau pieces), and an error message if a mode
failed or the reference ran out of its CPU limit. Unlike the pytest form it
records every example instead of stopping a strategy at its first failure.

Resumable: the examples come in streams (strategy, chunk) of --chunk examples
drawn with seed --seed + 1000 * chunk + strategy index; the streams are
interleaved (chunk 0 of every strategy, then chunk 1, ...) over -j worker
processes. Stop it at any time (Ctrl-C, kill); run the same command again and
every unfinished stream re-draws its examples (same seed, same sequence),
skips the ones already in the file and runs the rest (a finished stream
leaves a "stream_done" line; a case drawn twice in a stream is run once, so
a strategy can end with a few examples fewer than -n). A different --seed
gives new examples, in the same file or another.
At the end (and with --summary) it prints per strategy: examples, how many
are over 1e-3 F0, the max, and the count over 1e-3 among slack-impact
examples and among the others.
"""
import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")      # one core per worker: -j sets the parallelism

import argparse          # noqa: E402
import json              # noqa: E402
import multiprocessing   # noqa: E402
import signal            # noqa: E402
import sys               # noqa: E402
import time              # noqa: E402
from collections import Counter   # noqa: E402

from benchutil import ROOT  # noqa: E402,F401  (puts the repository on sys.path)

TOL = 1e-3      # F0 (SPEC 1.5)


class _CpuLimit(Exception):
    pass


def _on_sigprof(signum, frame):
    raise _CpuLimit


def _solvers_used():
    """Count the scipy solve_ivp calls by method (the reference mode's pieces
    and fallbacks) by wrapping scipy.integrate.solve_ivp in this process."""
    import scipy.integrate as si
    if getattr(si.solve_ivp, "_survey", None) is not None:
        return si.solve_ivp._survey
    used = Counter()
    orig = si.solve_ivp

    def counted(fun, t_span, y0, method="RK45", **kw):
        used[method] += 1
        return orig(fun, t_span, y0, method=method, **kw)
    counted._survey = used
    si.solve_ivp = counted
    return used


def run_example(T, case, strategy, cpu_limit):
    """One example: both modes, timed; a dict for the JSONL file."""
    import numpy as np
    rec = dict(strategy=strategy, case=repr(case))
    used = _solvers_used()
    used.clear()
    try:
        m = T.build(case, strategy)
        t, lmt, u, f = T.inputs(case)
        fr = f if strategy == "intramuscular-fes" else None
        rec["n_states"] = int(m.initial_state(lmt[0]).shape[0])
        c0 = time.process_time()
        rf = m.simulate(t, lmt, u, fr, mode="fast")
        c1 = time.process_time()
        rec["fast_cpu"] = c1 - c0
        if cpu_limit > 0:
            signal.setitimer(signal.ITIMER_PROF, cpu_limit)
        try:
            rr = m.simulate(t, lmt, u, fr, mode="reference")
        finally:
            signal.setitimer(signal.ITIMER_PROF, 0)
        rec["ref_cpu"] = time.process_time() - c1
        err = np.abs(rf.force_f0 - rr.force_f0)
        k = int(np.argmax(err))
        rec.update(err=float(err[k]), at=float(t[k]), slack=bool(T.slack_impact(rr.force_f0)),
                   fast_ok=bool(np.all(np.isfinite(rf.force_f0)) and np.all(rf.force_f0 >= 0.0)))
    except _CpuLimit:
        rec.update(err=None, msg=f"reference mode over the CPU limit of {cpu_limit:g} s")
    except Exception as e:     # a mode failed: recorded, the survey goes on
        rec.update(err=None, msg=f"{type(e).__name__}: {e}")
    rec["ref_solvers"] = dict(used)
    return rec


def run_stream(job):
    """Worker: one stream of examples (hypothesis, fixed seed); appends to out."""
    strategy, chunk, n, seed, max_units, out, done, cpu_limit, niceness = job
    if niceness:
        try:
            os.nice(niceness)
        except OSError:
            pass
    signal.signal(signal.SIGPROF, _on_sigprof)
    import hypothesis
    from hypothesis import HealthCheck, Phase, given, settings, strategies as st
    from tests.core import test_accuracy_envelope as T
    done = set(done)
    counter = [0]

    @hypothesis.seed(seed)
    @settings(max_examples=n, deadline=None, database=None, derandomize=False,
              phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def stream(data):
        case = data.draw(T.cases(strategy, max_units))
        seq = counter[0]
        counter[0] += 1
        if repr(case) in done:
            return
        done.add(repr(case))
        rec = run_example(T, case, strategy, cpu_limit)
        rec.update(chunk=chunk, seed=seed, seq=seq)
        with open(out, "a") as fh:        # one line per example, flushed at once
            fh.write(json.dumps(rec) + "\n")
    stream()
    with open(out, "a") as fh:       # the stream is complete (its duplicates skipped)
        fh.write(json.dumps(dict(stream_done=strategy, chunk=chunk, seed=seed,
                                 drawn=counter[0])) + "\n")
    return strategy, chunk, counter[0]


def load(out):
    recs = []
    if os.path.exists(out):
        with open(out) as fh:
            for line in fh:
                line = line.strip()
                if line:
                    try:
                        recs.append(json.loads(line))
                    except ValueError:     # a line cut by a kill: ignored (its example reruns)
                        pass
    return recs


def examples(recs):
    return [r for r in recs if "case" in r]


def summary(recs, strategies):
    lines = [f"{'strategy':22s} {'examples':>8s} {'>1e-3':>6s} {'max err':>9s} "
             f"{'slack: >1e-3/n':>15s} {'other: >1e-3/n':>15s} {'failed':>6s} "
             f"{'ref CPU med/max s':>18s}"]
    for s in strategies:
        rs = [r for r in recs if r["strategy"] == s]
        ok = [r for r in rs if r.get("err") is not None]
        sl = [r for r in ok if r["slack"]]
        ot = [r for r in ok if not r["slack"]]
        over = lambda x: sum(r["err"] > TOL for r in x)   # noqa: E731
        mx = max((r["err"] for r in ok), default=float("nan"))
        cpu = sorted(r["ref_cpu"] for r in ok)
        med = cpu[len(cpu) // 2] if cpu else float("nan")
        top = cpu[-1] if cpu else float("nan")
        lines.append(f"{s:22s} {len(rs):8d} {over(ok):6d} {mx:9.3g} "
                     f"{over(sl):>7d}/{len(sl):<7d} {over(ot):>7d}/{len(ot):<7d} "
                     f"{len(rs) - len(ok):6d} {med:8.2f}/{top:<9.1f}")
    return "\n".join(lines)


def main(argv=None):
    from tests.core.test_accuracy_envelope import STRATS
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=(
        "Example: nice -n 10 python bench/accuracy_survey.py --out /tmp/survey.jsonl -j 2 "
        "(stop any time; the same command resumes; --summary prints the table)"))
    p.add_argument("--out", required=True, help="JSONL file (appended to; resumable)")
    p.add_argument("-n", "--examples", type=int, default=200, help="per strategy (200)")
    p.add_argument("-j", "--processes", type=int, default=2, help="worker processes (2)")
    p.add_argument("--strategies", nargs="+", default=list(STRATS), choices=STRATS, metavar="S",
                   help="some of: " + ", ".join(STRATS) + " (all)")
    p.add_argument("--max-units", type=int, default=50, help="units per fiber type (50)")
    p.add_argument("--seed", type=int, default=9000, help="base seed (9000)")
    p.add_argument("--chunk", type=int, default=25, help="examples per stream (25)")
    p.add_argument("--cpu-limit", type=float, default=900.0,
                   help="CPU seconds per reference run, 0 = none (900): over it the "
                        "example is recorded as failed and the survey goes on")
    p.add_argument("--nice", type=int, default=10, help="workers' niceness increment (10)")
    p.add_argument("--summary", action="store_true", help="print the table of --out and exit")
    a = p.parse_args(argv)
    if a.summary:
        print(summary(examples(load(a.out)), a.strategies))
        return 0
    recs = load(a.out)
    complete = {(r["stream_done"], r["chunk"], r["seed"]) for r in recs if "stream_done" in r}
    recs = examples(recs)
    jobs = []
    nchunks = -(-a.examples // a.chunk)
    for c in range(nchunks):
        n = min(a.chunk, a.examples - c * a.chunk)
        for i, s in enumerate(STRATS):
            if s not in a.strategies:
                continue
            seed = a.seed + 1000 * c + i
            done = [r["case"] for r in recs
                    if r["strategy"] == s and r.get("seed") == seed and r.get("chunk") == c]
            if len(done) < n and (s, c, seed) not in complete:
                jobs.append((s, c, n, seed, a.max_units, a.out, done, a.cpu_limit, a.nice))
    print(f"{len(jobs)} streams to run ({len(recs)} examples already in {a.out})", flush=True)
    t0 = time.time()
    ctx = multiprocessing.get_context("spawn")
    pool = ctx.Pool(a.processes, maxtasksperchild=1)
    try:
        for s, c, k in pool.imap_unordered(run_stream, jobs):
            print(f"{time.time() - t0:8.0f} s  {s} chunk {c}: {k} examples drawn", flush=True)
        pool.close()
    except KeyboardInterrupt:
        pool.terminate()
        print("stopped: run the same command again to resume")
    pool.join()
    print(summary(examples(load(a.out)), a.strategies))
    return 0


if __name__ == "__main__":
    sys.exit(main())
