"""The simulator's subcommands of ``virtual-muscle``: simulate, export, plot.

Registered by :mod:`vm_core.cli`; the simulator (scipy, the C kernel) is imported only when
one of them runs, and ``plot`` imports its Qt renderer only for pictures.
"""
from __future__ import annotations

import csv
import os
import sys

import numpy as np

from .errors import VMError

STRATEGY_CHOICES = ["natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes"]
OUT_COLUMNS = ("time", "force", "activation", "force_f0", "fascicle_length", "fascicle_velocity")


class CLIError(VMError):
    """A command-line input problem (one line, exit status 1)."""


# -- helpers -----------------------------------------------------------------------

def open_model(db_path, muscle: str, recruitment=None, fiber_types=None):
    """A runnable model from a muscle database (.json/.mat) or an exported model file."""
    from .io import detect_kind, load
    if str(db_path).lower().endswith(".fmu"):
        raise CLIError(f"{db_path}: an FMU runs in FMI tools (FMPy, Simulink, OpenModelica, ...), not "
                       "here; give the muscle database or a .json model file")
    kind = detect_kind(db_path)
    import vm_core.model as vm_model
    if kind == "model":
        model = vm_model.load_model(db_path, muscle)
        if recruitment and vm_model.normalize_strategy(recruitment) != model.strategy:
            raise CLIError(f"{db_path}: the exported model of {muscle!r} is {model.strategy}; an exported model's "
                           "strategy is fixed (export it again with --recruitment)")
        return model
    if kind != "muscles":
        raise CLIError(f"{db_path}: is a fiber-type database; simulate needs a muscle database or a model file")
    mdb = load(db_path, fiber_types=fiber_types)
    if muscle not in mdb:
        raise CLIError(f"{db_path}: no muscle {muscle!r}; it has {', '.join(repr(n) for n in mdb.names() if n)}")
    return vm_model.build_model(mdb, muscle, recruitment=recruitment)


def read_input_csv(path) -> dict:
    """Columns time (s), length (m), activation and optional frequency (pps).

    UTF-8 with or without a byte-order mark; numbers in decimal notation
    ("1_5" is refused); the file must be a regular file under the size limit.
    """
    import io as _io

    from .fibertypes import _NUMBER_TEXT
    from .io import read_file_bytes
    data = read_file_bytes(path, "CSV file")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise CLIError(f"{path}: not a UTF-8 text CSV file") from None
    try:
        rows = list(csv.reader(_io.StringIO(text, newline="")))
    except csv.Error as e:
        raise CLIError(f"{path}: not a readable CSV file ({e})") from None
    if not rows:
        raise CLIError(f"{path}: empty CSV file; expected a header row with time,length,activation")
    header = [h.strip().lower() for h in rows[0]]
    missing = [c for c in ("time", "length", "activation") if c not in header]
    if missing:
        raise CLIError(f"{path}: bad CSV header {rows[0]!r}: missing column(s) {', '.join(missing)} "
                       "(need time, length, activation and optionally frequency)")
    cols = {c: header.index(c) for c in ("time", "length", "activation", "frequency") if c in header}
    data = {c: [] for c in cols}
    for k, row in enumerate(rows[1:], start=2):
        if not row or all(not x.strip() for x in row):
            continue
        for c, j in cols.items():
            cell = row[j].strip() if j < len(row) else ""
            if not _NUMBER_TEXT.fullmatch(cell):
                raise CLIError(f"{path}: line {k}: column {c!r} is not a number ({cell!r})")
            data[c].append(float(cell))
    if not data["time"]:
        raise CLIError(f"{path}: no data rows")
    out = {c: np.asarray(v, dtype=float) for c, v in data.items()}
    t = out["time"]
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise CLIError(f"{path}: time must be strictly increasing (data row {k + 1}: {t[k]!r} after {t[k - 1]!r})")
    from .model.inputs import check_trace
    from .model.spec import ModelError
    try:
        check_trace(t, out["length"], out["activation"], out.get("frequency"))
    except ModelError as e:
        raise CLIError(f"{path}: {e}") from None
    return out


def write_columns_csv(path, columns: dict) -> None:
    from .io.atomic import atomic_path
    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(names)
            for row in zip(*arrays):
                w.writerow([repr(float(x)) for x in row])


class Progress:
    """A text progress bar on stderr (only when it is a terminal or forced)."""

    def __init__(self, label: str, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.last = -1

    def __call__(self, fraction: float) -> None:
        pct = int(100 * min(max(fraction, 0.0), 1.0))
        if pct == self.last:
            return
        self.last = pct
        bar = "#" * (pct // 5) + "." * (20 - pct // 5)
        self.stream.write(f"\r{self.label} [{bar}] {pct:3d}%")
        if pct >= 100:
            self.stream.write("\n")
        self.stream.flush()


# -- subcommands -----------------------------------------------------------------------

#: A run expected to take longer than this (s) shows its progress on stderr.
PROGRESS_AFTER_S = 2.0
#: Rough cost of the fast mode per internal step (s): a base and a part per
#: unit (measured: about 1.2 us per 1 ms step for 2 lumped units, 4 us for 60 units).
COST_PER_STEP_S = 1.0e-6
COST_PER_STEP_UNIT_S = 5.0e-8


def expected_seconds(model, time) -> float:
    """A rough estimate of the fast mode's run time over *time* (s)."""
    span = float(time[-1] - time[0]) if len(time) > 1 else 0.0
    steps = span / model.hmax + len(time)
    return steps * (COST_PER_STEP_S + model.spec.n_units * COST_PER_STEP_UNIT_S)


def simulate_with_progress(model, time, length, activation, frequency=None, progress=None, chunks=50):
    """``model.simulate`` in pieces (each continuing from the last one's
    state, so the result is the same run), calling ``progress(fraction)``."""
    n = len(time)
    if progress is None or n < 3:
        return model.simulate(time, length, activation, frequency)
    edges = np.unique(np.linspace(0, n - 1, min(chunks, n - 1) + 1).round().astype(int))
    parts, state = [], None
    for a, b in zip(edges[:-1], edges[1:]):
        sl = slice(a, b + 1)
        r = model.simulate(time[sl], length[sl], activation[sl], None if frequency is None else frequency[sl],
                           state=state)
        state = model.get_state()
        parts.append(r if not parts else _drop_first(r))
        progress((b - edges[0]) / max(edges[-1] - edges[0], 1))
    return _join(model, parts, time)


def _drop_first(r):
    from dataclasses import replace
    return replace(r, **{c: getattr(r, c)[1:] for c in r.COLUMNS},
                   frequency=None if r.frequency is None else r.frequency[1:])


def _join(model, parts, time):
    from dataclasses import replace
    from .model.model import _ranges
    cols = {c: np.concatenate([getattr(p, c) for p in parts]) for c in parts[0].COLUMNS}
    freq = None if parts[0].frequency is None else np.concatenate([p.frequency for p in parts])
    warnings = [w for p in parts for w in p.warnings if not w.startswith("fascicle length outside")]
    rng = _ranges(cols["time"], cols["fascicle_length"])
    if rng:
        warnings.append("fascicle length outside 0.5..1.8 L0 during " + ", ".join(f"{a:g}-{b:g} s" for a, b in rng))
    return replace(parts[0], **cols, frequency=freq, out_of_range=bool(rng), out_of_range_intervals=rng,
                   warnings=list(dict.fromkeys(warnings)))


def _simulate(args) -> int:
    from .preprocess import activation_power, smooth_length
    model = open_model(args.db, args.muscle, args.recruitment, args.fiber_types)
    data = read_input_csv(args.input)
    freq = data.get("frequency")
    if model.needs_frequency and freq is None:
        raise CLIError(f"{args.input}: Intramuscular FES needs a 'frequency' column (pps)")
    length, activation = data["length"], data["activation"]
    try:
        if args.smooth_length is not None:
            length = smooth_length(data["time"], length, args.smooth_length)
        if args.activation_exponent is not None:
            activation = activation_power(activation, args.activation_exponent)
    except VMError as e:
        raise CLIError(f"{args.input}: {e}") from None
    progress = None
    if expected_seconds(model, data["time"]) > PROGRESS_AFTER_S:
        progress = Progress(f"simulating {model.name}")
    r = simulate_with_progress(model, data["time"], length, activation, freq, progress)
    write_columns_csv(args.output, {c: getattr(r, c) for c in OUT_COLUMNS})
    for w in r.warnings:
        print(f"warning: {args.input}: {w}", file=sys.stderr)
    print(f"simulated {model.name} ({model.strategy}, {len(r.time)} samples) -> {args.output}")
    return 0


def _export(args) -> int:
    from .io import detect_kind, load
    from .model.export import EXPORT_EXTENSIONS
    ext = os.path.splitext(args.output)[1].lower()
    if ext not in EXPORT_EXTENSIONS:
        raise CLIError(f"{args.output}: export writes a .json model file or a .fmu FMU (-o NAME.json or NAME.fmu)")
    if ext == ".fmu" and len(args.muscle) != 1:
        raise CLIError(f"{args.output}: an FMU holds one muscle; name exactly one --muscle")
    if detect_kind(args.db) != "muscles":
        raise CLIError(f"{args.db}: export needs a muscle database")
    mdb = load(args.db, fiber_types=args.fiber_types)
    missing = [n for n in args.muscle if n not in mdb]
    if missing:
        raise CLIError(f"{args.db}: no muscle {', '.join(map(repr, missing))}; it has "
                       f"{', '.join(repr(n) for n in mdb.names() if n)}")
    if ext == ".fmu":
        return _export_fmu(args, mdb)
    import vm_core.model as vm_model
    warnings = vm_model.export_file(mdb, args.muscle, args.output, recruitment=args.recruitment)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"exported {', '.join(args.muscle)} -> {args.output}")
    return 0


def _export_fmu(args, mdb) -> int:
    """``export ... -o NAME.fmu``: one muscle (checked by _export) as an FMI
    2.0 co-simulation FMU; says whether it carries a binary."""
    from vm_core.model.export import export_fmu
    res = export_fmu(mdb, args.muscle[0], args.output, recruitment=args.recruitment)
    for w in res.warnings:
        print(f"warning: {args.muscle[0]}: {w}", file=sys.stderr)
    if res.binary:
        print(f"exported {args.muscle[0]} -> {args.output} (FMI 2.0 co-simulation, {res.binary})")
    else:
        print(f"exported {args.muscle[0]} -> {args.output} (FMI 2.0 co-simulation, sources only)")
        print(res.message, file=sys.stderr)
    return 0


PROTOCOL_OPTIONS = {  # CLI option -> protocol keyword, for the protocols that take it
    "activation": "activation", "frequency": "frequency", "velocity": "velocity", "duration": "duration",
}


def _plot(args) -> int:
    import inspect

    from . import protocols as P
    if args.protocol not in P.PROTOCOLS:
        raise CLIError(f"unknown protocol {args.protocol!r}; choose one of {', '.join(P.PROTOCOLS)}")
    ext = os.path.splitext(args.output)[1].lower()
    if ext not in (".png", ".svg", ".csv"):
        raise CLIError(f"{args.output}: write .png, .svg or .csv")
    model = open_model(args.db, args.muscle, args.recruitment, args.fiber_types)
    func = {"twitch": P.twitch, "tetanus": P.tetanus, "activation-ramp": P.activation_ramp,
            "sine-activation": P.sine_activation, "stretch": P.length_ramp, "shortening": P.length_ramp,
            "force-length": P.force_length, "force-velocity": P.force_velocity}[args.protocol]
    params = inspect.signature(func).parameters
    kw = {}
    for opt, key in PROTOCOL_OPTIONS.items():
        v = getattr(args, opt)
        if v is None:
            continue
        if key not in params:
            raise CLIError(f"--{opt} does not apply to the {args.protocol} protocol")
        kw[key] = v
    if args.protocol in ("stretch", "shortening"):
        v = abs(kw.get("velocity", 1.0))
        kw["velocity"] = v if args.protocol == "stretch" else -v
    if "progress" in params:
        kw["progress"] = Progress(f"{P.PROTOCOLS[args.protocol]} of {model.name}")
    result = func(model, **kw)
    if ext == ".csv":
        if result.is_sweep:
            cols = {result.x_label: result.x, result.y_label: result.y}
            if result.passive is not None:
                cols["passive force (F0)"] = result.passive
        else:
            cols = {"time": result.time, "length": result.length, "activation": result.activation,
                    "frequency": result.frequency, "force": result.force, "force_f0": result.force_f0,
                    "fascicle_length": result.fascicle_length, "fascicle_velocity": result.fascicle_velocity}
        write_columns_csv(args.output, cols)
    else:
        from vm_gui.plotcli import render
        render(result, args.output, title=f"{model.name}: {result.label} ({model.strategy})")
    print(f"{result.label} of {model.name} -> {args.output}")
    return 0


def register(sub) -> None:
    """Add simulate, export and plot to the subparsers *sub*."""
    s = sub.add_parser("simulate", help="run a muscle on an input CSV (time, length m, activation[, frequency])")
    s.add_argument("db", help="muscle database (.json/.mat) or exported model file")
    s.add_argument("--muscle", required=True)
    s.add_argument("--input", required=True, help="CSV with time (s), length (m), activation[, frequency (pps)]")
    s.add_argument("--output", required=True, help="CSV written with time, force (N), activation, force_f0, "
                   "fascicle_length (L0), fascicle_velocity (L0/s)")
    s.add_argument("--recruitment", choices=STRATEGY_CHOICES, help="default: the database's strategy")
    s.add_argument("--fiber-types", help="fiber-type database (overrides the stored one)")
    s.add_argument("--smooth-length", type=float, metavar="HZ",
                   help="low-pass the length column first (zero-phase 2nd-order Butterworth; evenly spaced rows, "
                        "cut-off below half the row rate)")
    s.add_argument("--activation-exponent", type=float, metavar="X",
                   help="replace activation u by u^X first (0 < X <= 1; the manual suggests 1/2, or 1/3 below "
                        "5 units per type)")
    s.set_defaults(func=_simulate)

    e = sub.add_parser("export", help="write muscles as a self-contained runnable model file (.json) "
                       "or one muscle as an FMI 2.0 co-simulation FMU (.fmu)")
    e.add_argument("db", help="muscle database (.json/.mat)")
    e.add_argument("--muscle", required=True, action="append", help="muscle name (repeat for several)")
    e.add_argument("-o", "--output", required=True, help="model file (.json) or FMU (.fmu, one muscle)")
    e.add_argument("--recruitment", choices=STRATEGY_CHOICES, help="default: the database's strategy")
    e.add_argument("--fiber-types", help="fiber-type database (overrides the stored one)")
    e.set_defaults(func=_export)

    from .protocols import PROTOCOLS
    p = sub.add_parser("plot", help="a test response as a picture (.png/.svg) or data (.csv)")
    p.add_argument("db", help="muscle database (.json/.mat) or exported model file")
    p.add_argument("--muscle", required=True)
    p.add_argument("--protocol", required=True, help=", ".join(PROTOCOLS))
    p.add_argument("-o", "--output", required=True, help=".png, .svg or .csv")
    p.add_argument("--recruitment", choices=STRATEGY_CHOICES, help="default: the database's strategy")
    p.add_argument("--fiber-types", help="fiber-type database (overrides the stored one)")
    p.add_argument("--activation", type=float, help="activation 0..1 (tetanus, ramps, sweeps)")
    p.add_argument("--frequency", type=float, help="stimulus frequency, pps (Intramuscular FES)")
    p.add_argument("--velocity", type=float, help="ramp velocity, L0/s (stretch, shortening)")
    p.add_argument("--duration", type=float, help="duration, s (twitch, tetanus, sine activation)")
    p.set_defaults(func=_plot)
