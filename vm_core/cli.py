"""The ``virtual-muscle`` command line.

Subcommands: ``convert`` and ``info`` (here), and the simulator's
``simulate``, ``export`` and ``plot`` (:mod:`vm_core.cli_sim`).  None of them needs Qt
except ``plot``, which imports its renderer only when it runs.  Errors print
one line and exit with status 1 (2 for usage errors).
"""
from __future__ import annotations

import argparse
import sys

from .errors import VMError  # noqa: F401  (error_line uses it)


def _convert(args) -> int:
    from .io import load
    db = load(args.input, fiber_types=getattr(args, "fiber_types", None))
    for r in getattr(db, "load_report", []):
        print(f"note: {args.input}: {r}", file=sys.stderr)
    written = db.save(args.output)      # never replaces a different fiber-type file (the CLI never asks)
    kind = "fiber-type" if db.kind == "fiber-types" else "muscle"
    extra = "".join(f" (and its fiber types -> {w})" for w in written[1:])
    print(f"converted {kind} database {args.input} -> {args.output}{extra}")
    return 0


def format_info(db) -> str:
    """A readable summary of a database (fiber types, or muscles with derived values)."""
    from .muscles import RECRUITMENT, OUTPUTS
    lines = []
    if db.kind == "fiber-types":
        g = db.general
        lines.append(f"Fiber-type database {db.path or '(untitled)'}: {len(db)} fiber types")
        lines.append(f"  sarcomere length {g.sarcomere_length:g} um, specific tension {g.specific_tension:g} "
                     f"N/cm^2, viscosity {g.viscosity:g}")
        lines.append(f"  PE1 c1={g.c1:g} k1={g.k1:g} Lr1={g.Lr1:g}; PE2 c2={g.c2:g} k2={g.k2:g} Lr2={g.Lr2:g}; "
                     f"tendon cT={g.cT:g} kT={g.kT:g} LrT={g.LrT:g}")
        lines.append(f"  {'name':<12}{'rank':>6}{'f0.5 pps':>10}{'V0.5 L0/s':>11}{'Vmax':>9}"
                     f"{'Fmin':>6}{'Fmax':>6}  sag  yield")
        for ft in db.fiber_types:
            lines.append(f"  {ft.name or '(unnamed)':<12}{ft.recruitment_rank:>6g}{ft.f05:>10.4g}{ft.v05:>11.4g}"
                         f"{ft.Vmax:>9.4g}{ft.fmin:>6g}{ft.fmax:>6g}  {'yes' if ft.has_sag else 'no ':<4} "
                         f"{'yes' if ft.has_yield else 'no'}")
    else:
        lines.append(f"Muscle database {db.path or '(untitled)'}: {len(db)} muscles")
        lines.append(f"  fiber types: {db.fiber_type_path or db.fiber_type_db.path} "
                     f"({', '.join(db.columns())})")
        lines.append(f"  recruitment: {RECRUITMENT[db.recruitment][0]}; additional outputs: "
                     f"{', '.join(OUTPUTS[o] for o in db.outputs) or 'none'}")
        cols = db.columns()
        head = f"  {'name':<26}{'mass g':>8}{'L0 cm':>7}{'L0T cm':>7}{'Lpath':>7}{'Ur':>6}" \
               f"{'PCSA cm2':>10}{'F0 N':>9}{'Lmax':>7}  " + "  ".join(f"{c:>8}" for c in cols)
        lines.append(head)
        for m in db.muscles:
            d = db.derived(m)
            lines.append(f"  {m.name or '(unnamed)':<26}{m.mass:>8.4g}{m.L0:>7.4g}{m.L0T:>7.4g}{m.Lpath:>7.4g}"
                         f"{m.Ur:>6.3g}{d.pcsa:>10.4g}{d.f0:>9.4g}{d.lmax:>7.4g}  "
                         + "  ".join(f"{m.allocation(c).text():>8}" for c in cols))
    for r in getattr(db, "load_report", []):
        lines.append(f"  note: {r}")
    return "\n".join(lines)


def _info(args) -> int:
    from .io import load
    db = load(args.file, fiber_types=getattr(args, "fiber_types", None))
    print(format_info(db))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="virtual-muscle",
                                description="Virtual Muscle: databases, simulation and export without MATLAB")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    c = sub.add_parser("convert", help="convert a fiber-type or muscle database between .mat and .json")
    c.add_argument("input")
    c.add_argument("output")
    c.add_argument("--fiber-types", help="fiber-type database for a muscle database (overrides the stored one)")
    c.set_defaults(func=_convert)
    i = sub.add_parser("info", help="print a readable summary of a database")
    i.add_argument("file")
    i.add_argument("--fiber-types", help="fiber-type database for a muscle database (overrides the stored one)")
    i.set_defaults(func=_info)
    from . import cli_sim  # simulate, export, plot (the simulator is imported when they run)
    cli_sim.register(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"virtual-muscle {args.command}: interrupted", file=sys.stderr)
        return 130
    except BaseException as e:     # one line on stderr, exit 1, never a traceback (SPEC 8)
        if isinstance(e, SystemExit):
            raise
        print(f"virtual-muscle {args.command}: error: {error_line(e, args)}", file=sys.stderr)
        return 1


def error_line(e: BaseException, args=None) -> str:
    """One line describing *e*, naming the file where the error does not."""
    if isinstance(e, KeyError) and e.args:
        msg = f"missing {e.args[0]!r}"
    elif isinstance(e, (VMError, OSError, ValueError)):
        msg = str(e)
    elif isinstance(e, RecursionError):
        msg = "the input is nested too deeply"
    elif isinstance(e, MemoryError):
        msg = "out of memory reading the input"
    else:
        msg = f"{type(e).__name__}: {e}"
    if isinstance(e, OSError) and e.filename and str(e.filename) not in msg:
        msg = f"{e.filename}: {msg}"
    files = [str(v) for k, v in vars(args or object()).items() if k in ("file", "input", "db", "output")
             and isinstance(v, str)]
    if files and not any(f in msg for f in files):
        msg = f"{files[0]}: {msg}"
    msg = " ".join(msg.split())
    return msg[:2000]


if __name__ == "__main__":
    sys.exit(main())
