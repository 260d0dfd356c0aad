#!/usr/bin/env python
"""A/B benchmark of two hemkit revisions: same operations, same run, ratios to the C reference.

Issue 21 asks that the redesign leave every benchmark ratio within 3 % of before, measured in the
same run. This script extracts two revisions (default ``5dc34bd``, main before the redesign, and
``HEAD``) with ``git archive`` into a work directory, and times a fixed list of public operations
that both APIs have (180/90-degree forward ``simulate`` with each table layout at 40x40 and 80x80,
``hk.invert`` with a cold and a warm-started search, the Ch. 4 sliding-mode loop, a short Ch. 5
adaptive loop, the Ch. 6 cost + adjoint gradient, an SMA simulate, a least-squares calibration fit,
the Prandtl-Ishlinskii and Preisach inverses).

How it measures:

* every revision runs in its own fresh subprocess per round, with its own ``NUMBA_CACHE_DIR``
  (warmed once before the rounds), ``PYTHONPATH`` = that tree's ``src``, both pinned to core 0,
  ``HEMKIT_PREFER_512=1`` for both (5dc34bd turned 512-bit vectors on by default, main makes it
  opt-in; ``--numba-defaults`` runs each revision with its own default instead);
* rounds alternate A, B, A, B, ... (``--rounds``, default 5); within a round each operation runs
  once untouched, then ``--repeats`` times; the minimum CPU time (``time.process_time``) and the
  minimum wall time are kept;
* the C reference kernel (``benchmarks/refkernel`` of the B tree, built once with run.sh's flags)
  is run inside the same subprocess before and after the operations; each row's "x C" is the
  operation's wall time over (its nominal steps x the mean C ns/step of the row's kernel), i.e.
  the time in units of C steps measured at the same moment, which cancels most machine load;
* the table prints, per row, x C for A and B (medians over rounds), B/A of the CPU times and B/A
  of the x C values (median over rounds, with the min..max over rounds), and whether the outputs
  of A and B are bit-identical (else the largest absolute and relative difference);
* an operation that fails in one revision prints why in its row; the others continue.

The trees and numba caches are kept under ``--workdir`` keyed by the git tree hash, so a rerun
skips the compilation (``--clean`` starts afresh). Only ``src/`` of each revision is used.

Run (from the repository root)::

    python tools/ab_bench.py                      # 5dc34bd vs HEAD, 5 rounds (867 s at load 15, 367 s
                                                  # of it compiling B's fresh cache)
    python tools/ab_bench.py --quick              # 3 rounds, shorter series
    python tools/ab_bench.py --a main~3 --b HEAD --only fwd180 --rounds 7
    python tools/ab_bench.py --list               # the operations
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
C_FLAGS = ["-std=c99", "-O3", "-march=native", "-ffp-contract=fast"]
#: result attributes that are timings, not outputs (never compared)
TIMING_KEYS = {"elapsed", "seconds", "wall", "cpu", "duration"}


# ----------------------------------------------------------------------------- the operations
# Each operation: name -> (C kernel, grid n, nominal steps, setup(quick) -> run()); run() returns
# the outputs to compare. Setups use only API present in both 5dc34bd and main.
def _sine(steps, amp=2e6, period=1000):
    import numpy as np

    k = np.arange(steps + 1)
    return 1e-4 * k, amp * np.sin(2 * np.pi * k / period)


def _quantized():
    from hemkit.tables import QuantizedInputs

    return QuantizedInputs(-2e6, 2e6, 257)


def _forward(kind, layout, n, dense=False):
    def setup(quick):
        import hemkit as hk

        cls = hk.Ferroelectric180 if kind == "180" else hk.Ferroelectric90
        extra = {"interleave": 4} if layout == "interleaved" else {}
        m = cls.from_preset(grid=hk.GridParams(n, n), dt=1e-4, table=layout, input_set=_quantized(), **extra)
        if dense and hasattr(m.table, "with_band"):  # main's active-band step off (5dc34bd has none)
            m.table = m.table.with_band("off")
        t, u = _sine(_forward_steps(n, quick))
        return lambda: m.simulate(t, u).outputs

    return setup


def _forward_steps(n, quick):
    return (40_000 if n == 40 else 10_000) // (4 if quick else 1)


def _invert(warm):
    def setup(quick):
        import numpy as np

        import hemkit as hk

        m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(40, 40), dt=1e-4, table="shifted",
                                            input_set=_quantized())  # fmt: skip
        steps = _invert_steps(quick)
        t, u = _sine(steps, amp=1.6e6)
        targets = m.simulate(t, u).outputs[0] * (1 + 0.02 * np.cos(7 * np.arange(t.size) / steps))

        def run():
            r = hk.invert(m, t, targets, warm_start=warm)
            return {"inputs": r.inputs, "outputs": r.outputs, "forward_calls": r.forward_calls}

        return run

    return setup


def _invert_steps(quick):
    return 4_000 // (4 if quick else 1)


def _smc(table):
    def setup(quick):
        return _smc_setup(quick, table)

    return setup


def _smc_setup(quick, table):
    import warnings

    import numpy as np

    import hemkit as hk
    from hemkit.loop import build_sliding_mode_models, simulate_closed_loop

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hk.HemkitWarning)
        plant, inv, rod = build_sliding_mode_models(grid=hk.GridParams(80, 80), dt=1e-4, control_every=10,
                                                    table=table)  # fmt: skip
    t = 1e-4 * np.arange(_smc_steps(quick))
    w = 20 * np.pi
    yd = 1e-4 * np.sin(w * t) + 3e-4
    dyd = 1e-4 * w * np.cos(w * t)

    def run():
        ctrl = hk.SlidingModeController(rod, lam=10.0, eta=1e-3, e_max=0.56184)
        return simulate_closed_loop(plant, rod, ctrl, t, yd, reference_derivative=dyd, inverse_model=inv,
                                    coupling="implicit")  # fmt: skip

    return run


def _smc_steps(quick):
    return 5_000 // (2 if quick else 1)


def _adaptive(quick):
    from hemkit.controllers.adaptive import seed_ch5_setup, simulate_adaptive
    from hemkit.params import GridParams

    s = seed_ch5_setup(grid=GridParams(48, 48), n_points=_adaptive_steps(quick))

    def run():
        return simulate_adaptive(s["composite"], s["stage"], s["model"], s["basis"], s["true_weights"],
                                 s["initial_weights"], s["timepts"], s["reference"])  # fmt: skip

    return run


def _adaptive_steps(quick):
    return 12_000 // (4 if quick else 1)


def _optimal(quick):
    import numpy as np

    from hemkit import GridParams
    from hemkit.controllers.optimal import ControlParameterization, RodStrainPlant, TrackingProblem

    plant = RodStrainPlant.from_preset(grid=GridParams(24, 24))
    ctrl = ControlParameterization(5.0, 50, dt=0.01)
    ref = plant.simulate(ctrl.dt, 0.5e6 + 0.25e6 * np.sin(2 * np.pi * ctrl.timepts))["strain"]
    prob = TrackingProblem(plant, ctrl, ref, executor="serial")
    x = np.full(50, 0.45e6) + 2e4 * np.sin(np.arange(50))

    def run():
        r = prob.evaluate(x)
        return {"value": r.value, "gradient": r.gradient}

    return run


def _sma(quick):
    import numpy as np

    import hemkit as hk

    m = hk.ShapeMemoryAlloy.from_preset(grid=hk.GridParams(24, 24))
    n = _sma_steps(quick)
    temps = np.concatenate([np.linspace(400.0, 250.0, n // 2), np.linspace(250.0, 400.0, n - n // 2)])
    u = np.vstack([np.full(n, 1.5e8), temps])
    t = 0.5 * np.arange(n)
    return lambda: m.simulate(t, u, "austenite").outputs


def _sma_steps(quick):
    return 2_000 // (2 if quick else 1)


_CAL_TRUTH = dict(remanence_polarization=0.3, inverse_susceptibility=1.0308e7, coercive_mean=7.581e5,
                  coercive_log_std=0.3387, interaction_std=1.2217e5)  # fmt: skip
_CAL_START = dict(remanence_polarization=0.26, inverse_susceptibility=1.25e7, coercive_mean=6.6e5,
                  coercive_log_std=0.39, interaction_std=1.45e5)  # fmt: skip


def _calibrate(quick):
    import numpy as np

    from hemkit.calibrate import FitProblem, Record, fit

    n = 1000
    s = np.linspace(0.0, 1.0, n)
    u = 1.8e6 * np.sin(4 * np.pi * s) * np.minimum(1.0, 0.3 + s)
    p0 = FitProblem(Record(u, np.zeros(n)), "pzt_180deg_smith2005", list(_CAL_TRUTH), start=_CAL_START,
                    grid=32, rates="athermal", method="slow_input")  # fmt: skip
    prob = p0.with_records(p0.synthetic_records(_CAL_TRUTH, 2e-3, seed=1))

    def run():
        r = fit(prob)
        return {"values": [r.values[k] for k in _CAL_TRUTH], "std": [r.std[k] for k in _CAL_TRUTH]}

    return run


def _pi_inverse(quick):
    import numpy as np

    from hemkit.classical import PrandtlIshlinskii

    e = 2e6
    r = np.arange(1, 51) * 2 * e / 102
    w = 1e-7 * np.exp(-(((r - 0.75e6) / 0.35e6) ** 2))
    m = PrandtlIshlinskii(r, w, linear_weight=5e-8, input_range=(-e, e))
    steps = _classical_steps(quick)
    t, u = _sine(steps)
    u = u * (1 - 0.7 * np.arange(t.size) / steps)
    y = m.simulate(t, u).outputs[0]
    return lambda: m.invert(t, y, n_levels=257).inputs


def _preisach_inverse(quick):
    import numpy as np

    from hemkit.classical import PreisachModel

    e = 2e6
    mu = PreisachModel(np.tril(np.ones((16, 16))), (-e, e))
    a, b = mu.alpha, mu.beta
    dens = np.exp(-0.5 * (((a - b) / 2 - 0.75e6) / 0.25e6) ** 2 - 0.5 * (((a + b) / 2) / 0.3e6) ** 2)
    m = PreisachModel(0.4 * dens / dens.sum(), (-e, e), linear_weight=5e-8)
    steps = _classical_steps(quick) // 4
    t, u = _sine(steps)
    u = u * (1 - 0.7 * np.arange(t.size) / steps)
    y = m.simulate(t, u).outputs[0]
    return lambda: m.invert(t, y, n_levels=257).inputs


def _classical_steps(quick):
    return 100_000 // (4 if quick else 1)


def operations():
    """The operations: name -> (C kernel, grid n, nominal-steps(quick), setup(quick))."""
    ops = {}
    for kind, kern in (("180", "fwd180"), ("90", "fwd90")):
        for layout in ("naive", "shifted", "interleaved"):
            ckern = "fwd180_naive" if (kind == "180" and layout == "naive") else f"{kern}_shift"
            for n in (40, 80):
                ops[f"fwd{kind}.{layout}.{n}"] = (ckern, n, lambda q, n=n: _forward_steps(n, q),
                                                  _forward(kind, layout, n))  # fmt: skip
    for layout in ("naive", "shifted"):  # the dense step alone, where main's auto choice takes the band
        ops[f"fwd180.{layout}.80.dense"] = ("fwd180_naive" if layout == "naive" else "fwd180_shift", 80,
                                            lambda q: _forward_steps(80, q),
                                            _forward("180", layout, 80, dense=True))  # fmt: skip
    ops["invert.cold"] = ("inv180_shift", 40, _invert_steps, _invert(False))
    ops["invert.warm"] = ("inv180_shift", 40, _invert_steps, _invert(True))
    # the table layout is explicit: main's default became 'naive' (5dc34bd's was 'shifted')
    ops["smc.ch4.shifted"] = ("fwd90_shift", 80, _smc_steps, _smc("shifted"))
    ops["smc.ch4.naive"] = ("fwd90_shift", 80, _smc_steps, _smc("naive"))
    ops["adaptive.ch5"] = ("fwd180_shift", 40, _adaptive_steps, _adaptive)
    ops["optimal.costgrad"] = ("fwd90_shift", 40, lambda q: 501, _optimal)
    ops["sma.simulate"] = ("fwd90_shift", 40, _sma_steps, _sma)
    ops["calibrate.fit"] = ("fwd180_shift", 40, lambda q: 1000, _calibrate)
    ops["pi.invert"] = ("inv180_shift", 40, _classical_steps, _pi_inverse)
    ops["preisach.invert"] = ("inv180_shift", 40, lambda q: _classical_steps(q) // 4, _preisach_inverse)
    return ops


# ----------------------------------------------------------------------------- worker side
def _flatten(obj, prefix="", depth=0):
    """Numeric content of a result as {name: ndarray} (dataclass fields, dicts, arrays, numbers)."""
    import numpy as np

    out = {}
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "biuf":
            out[prefix or "value"] = obj
        return out
    if isinstance(obj, (int, float, np.number, bool)):
        out[prefix or "value"] = np.asarray(obj)
        return out
    if isinstance(obj, (list, tuple)):
        try:
            arr = np.asarray(obj, dtype=float)
            out[prefix or "value"] = arr
        except (TypeError, ValueError):
            pass
        return out
    if depth > 2:
        return out
    if isinstance(obj, dict):
        items = obj.items()
    elif dataclasses.is_dataclass(obj):
        items = ((f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj))
    else:
        return out
    for k, v in items:
        if str(k) in TIMING_KEYS:
            continue
        out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k), depth + 1))
    return out


def _run_c(binary, pairs, seconds):
    """{(kernel, n): ns/step} from one run of the C reference over the needed kernels and grids."""
    res = {}
    for kern in sorted({k for k, _ in pairs}):
        grids = sorted({n for k, n in pairs if k == kern})
        args = [binary, "-t", str(seconds), "-r", "3", "-k", kern]
        for n in grids:
            args += ["-g", f"{n},{n}"]
        try:
            proc = subprocess.run(args, capture_output=True, text=True, timeout=300, check=True)
        except (OSError, subprocess.SubprocessError):
            continue
        for line in proc.stdout.splitlines():
            parts = line.split()
            if len(parts) >= 4 and not line.startswith("#") and "x" in parts[0]:
                # the fastest repeat (as for hemkit: the machine is shared), else the median
                fastest = line.split("[min ", 1)[1].split()[0] if "[min " in line else parts[3]
                res[(parts[1], int(parts[0].split("x")[0]))] = float(fastest)
    return res


def worker(args) -> int:
    """Time the selected operations in this process (hemkit from PYTHONPATH); write JSON."""
    import warnings

    import numpy as np

    warnings.simplefilter("ignore")
    if args.pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    t0 = time.perf_counter()
    import hemkit as hk

    if args.warm:  # compile (or load) every kernel into this revision's cache once
        hk.warmup()
    result = {"warmup_s": time.perf_counter() - t0, "ops": {}, "hemkit": hk.__file__}
    ops = operations()
    names = args.ops.split(",")
    pairs = [(ops[n][0], ops[n][1]) for n in names]
    c_before = {} if args.warm else _run_c(args.cref, pairs, args.c_seconds)
    outputs = {}
    for name in names:
        rec = {}
        try:
            run = ops[name][3](args.quick)
            out = run()  # untimed: touches the code path, loads the cache, builds lazy tables
            cpu, wall = [], []
            for _ in range(0 if args.warm else args.repeats):
                c0, w0 = time.process_time(), time.perf_counter()
                run()
                cpu.append(time.process_time() - c0)
                wall.append(time.perf_counter() - w0)
            rec = {"cpu": min(cpu, default=None), "wall": min(wall, default=None)}
            if args.save:
                for k, v in _flatten(out).items():
                    outputs[f"{name}|{k}"] = np.asarray(v)
        except Exception as exc:  # noqa: BLE001 - a failing row must not stop the others
            rec = {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"[:160]}
        result["ops"][name] = rec
    c_after = {} if args.warm else _run_c(args.cref, pairs, args.c_seconds)
    result["c"] = {f"{k}@{n}": [v, c_after.get((k, n))] for (k, n), v in c_before.items()}
    if args.save and outputs:
        np.savez(args.save, **outputs)
    Path(args.json).write_text(json.dumps(result))
    return 0


# ----------------------------------------------------------------------------- parent side
def _git(*a) -> str:
    return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def _extract(rev: str, workdir: Path) -> tuple[str, Path]:
    """The commit of ``rev`` and a directory holding its ``src`` (extracted once per tree hash)."""
    commit = _git("rev-parse", "--verify", f"{rev}^{{commit}}")
    tree = _git("rev-parse", f"{commit}:src")  # keyed by src/ alone: a docs-only commit reuses the cache
    dest = workdir / f"tree-{tree[:12]}"
    if not (dest / "src" / "hemkit" / "__init__.py").exists():
        tmp = Path(tempfile.mkdtemp(dir=workdir))
        archive = subprocess.run(["git", "archive", commit, "src"], cwd=ROOT, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(tmp)], input=archive.stdout, check=True)
        shutil.rmtree(dest, ignore_errors=True)
        tmp.rename(dest)
    return commit, dest


def _build_c(b_commit: str, workdir: Path) -> Path | None:
    """Compile the C reference of the B revision (else this checkout's) with run.sh's flags."""
    try:
        src = _git("show", f"{b_commit}:benchmarks/refkernel/refkernel.c")
    except subprocess.CalledProcessError:
        path = ROOT / "benchmarks" / "refkernel" / "refkernel.c"
        if not path.exists():
            return None
        src = path.read_text()
    c_file = workdir / "refkernel.c"
    c_file.write_text(src)
    binary = workdir / "refkernel"
    flags = list(C_FLAGS)
    try:
        if "avx512f" in Path("/proc/cpuinfo").read_text():
            flags.append("-mprefer-vector-width=512")
    except OSError:
        pass
    try:
        cmd = ["gcc", *flags, "-o", str(binary), str(c_file), "-lm"]
        subprocess.run(cmd, check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return binary


def _spawn(tree: Path, cache: Path, args, names, json_path, save=None, warm=False, cref=None):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "HEMKIT_", "PYTHON"))}
    env.update(PYTHONPATH=str(tree / "src"), NUMBA_CACHE_DIR=str(cache), MPLBACKEND="Agg",
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")  # fmt: skip
    if not args.numba_defaults:
        env["HEMKIT_PREFER_512"] = "1"
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--ops", ",".join(names),
           "--json", str(json_path), "--repeats", str(args.repeats),
           "--c-seconds", str(args.c_seconds)]  # fmt: skip
    cmd += ["--quick"] * args.quick + ["--warm"] * warm + ["--no-pin"] * (not args.pin)
    cmd += ["--cref", str(cref or "")] + (["--save", str(save)] if save else [])
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=str(json_path.parent), capture_output=True, text=True)
    secs = time.perf_counter() - t0
    if proc.returncode != 0 or not json_path.exists():
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
        return None, f"worker exit {proc.returncode}: {tail[0][:160]}", secs
    return json.loads(json_path.read_text()), "", secs


def _compare(a_npz: Path, b_npz: Path, name: str) -> str:
    """'identical (n arrays)' or the differing arrays, largest relative difference first."""
    import numpy as np

    if not (a_npz.exists() and b_npz.exists()):
        return "n/a"
    with np.load(a_npz) as fa, np.load(b_npz) as fb:
        ka = {k.split("|", 1)[1] for k in fa.files if k.startswith(name + "|")}
        kb = {k.split("|", 1)[1] for k in fb.files if k.startswith(name + "|")}
        common = sorted(ka & kb)
        if not common:
            return "n/a"
        diffs = []
        for k in common:
            x, y = fa[f"{name}|{k}"], fb[f"{name}|{k}"]
            if x.shape != y.shape:
                diffs.append((np.inf, f"`{k}` shape {x.shape} vs {y.shape}"))
                continue
            if x.tobytes() == y.tobytes():
                continue
            x, y = x.astype(float), y.astype(float)
            if not np.array_equal(np.isfinite(x), np.isfinite(y)):
                diffs.append((np.inf, f"`{k}` non-finite entries differ"))
                continue
            fin = np.isfinite(x)
            d = np.abs(x[fin] - y[fin])
            if not d.size or d.max() == 0.0:
                continue  # e.g. -0.0 vs 0.0
            scale = max(float(np.abs(x[fin]).max()), 1e-300)
            diffs.append((d.max() / scale, f"`{k}` {d.max():.2g} (rel {d.max() / scale:.1g})"))
        extra = sorted(ka ^ kb)
        note = f"; not compared (in one only): {', '.join(extra[:3])}{'...' if len(extra) > 3 else ''}" \
            if extra else ""
        if not diffs:
            return f"identical ({len(common)} arrays){note}"
        diffs.sort(key=lambda t: -t[0])
        shown = "; ".join(t for _, t in diffs[:3])
        more = f" +{len(diffs) - 3} more" if len(diffs) > 3 else ""
        return f"{len(diffs)} of {len(common)} differ: {shown}{more}{note}"


def _xs(vals):
    vals = [x for x in vals if x]
    return f"{statistics.median(vals):.2f}" if vals else "n/a"


def _verdict(ratios, tol=0.03):
    """'within 3 %' (median), else slower/faster 'in every round' or 'within noise'."""
    med = statistics.median(ratios)
    if len(ratios) < 3:
        return f"{100 * (med - 1):+.0f} %, {len(ratios)} round(s): no verdict"
    if abs(med - 1.0) <= tol:
        return f"within {100 * tol:.0f} %"
    if min(ratios) > 1.0:
        return f"{100 * (med - 1):+.0f} %, slower in every round"
    if max(ratios) < 1.0:
        return f"{100 * (med - 1):+.0f} %, faster in every round"
    return f"{100 * (med - 1):+.0f} %, within noise"


def _fmt_spread(vals):
    if not vals:
        return "n/a"
    med = statistics.median(vals)
    return f"{med:.3f} [{min(vals):.3f}-{max(vals):.3f}]"


def _machine() -> str:
    """One line: CPU model, cores, AVX-512, Python, NumPy and numba versions (both trees share them)."""
    import platform

    cpu, avx = platform.processor() or "unknown CPU", False
    try:
        text = Path("/proc/cpuinfo").read_text()
        names = [ln.split(":", 1)[1].strip() for ln in text.splitlines() if ln.startswith("model name")]
        cpu = names[0] if names else cpu
        avx = "avx512f" in text
    except OSError:
        pass
    try:
        import numba
        import numpy

        vers = f", NumPy {numpy.__version__}, numba {numba.__version__}"
    except ImportError:
        vers = ""
    avx_s = " (AVX-512)" if avx else ""
    return f"{cpu}, {os.cpu_count()} cores{avx_s}, Python {platform.python_version()}{vers}"


def parent(args) -> int:
    """Extract both revisions, warm their caches, run the alternating rounds, print the table."""
    ops = operations()
    names = [n for n in ops if not args.only or any(s in n for s in args.only.split(","))]
    if not names:
        print(f"no operation matches {args.only!r}; see --list", file=sys.stderr)
        return 2
    workdir = Path(args.workdir)
    if args.clean:
        shutil.rmtree(workdir, ignore_errors=True)
    workdir.mkdir(parents=True, exist_ok=True)
    run_dir = Path(tempfile.mkdtemp(prefix="run-", dir=workdir))
    revs = {}
    for label, rev in (("A", args.a), ("B", args.b)):
        commit, tree = _extract(rev, workdir)
        revs[label] = (rev, commit, tree, workdir / f"numba-{tree.name[5:]}")
    cref = _build_c(revs["B"][1], workdir)
    t_start = time.perf_counter()
    print(f"# A = {args.a} ({revs['A'][1][:9]}), B = {args.b} ({revs['B'][1][:9]})")
    print(f"# machine: {_machine()}; workers pinned to core 0: {args.pin}; "
          f"HEMKIT_PREFER_512={'(each default)' if args.numba_defaults else '1'}")
    print(f"# command: {' '.join([Path(sys.argv[0]).name, *sys.argv[1:]])}")
    print(f"# load average at start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"# C reference: {cref or 'not built (no gcc or no refkernel.c): x C columns n/a'}")
    for label, (_, _, tree, cache) in revs.items():
        res, err, secs = _spawn(tree, cache, args, names, run_dir / f"warm{label}.json", warm=True, cref=cref)
        print(f"# warm {label}: {secs:.1f} s{' ' + err if err else ''}", flush=True)
    data = {lab: [] for lab in revs}
    for r in range(args.rounds):
        for label in ("A", "B"):
            _, _, tree, cache = revs[label]
            save = run_dir / f"out{label}.npz" if r == 0 else None
            json_path = run_dir / f"r{r}{label}.json"
            res, err, secs = _spawn(tree, cache, args, names, json_path, save=save, cref=cref)
            data[label].append(res if res is not None else {"error": err})
            msg = f"# round {r + 1}/{args.rounds} {label}: {secs:.1f} s{' ' + err if err else ''}"
            print(msg, flush=True)
    rows = _table(names, ops, data, run_dir, args)
    print(f"# load average at end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}; "
          f"total {time.perf_counter() - t_start:.0f} s")  # fmt: skip
    print("\n".join(rows))
    if not args.keep:
        shutil.rmtree(run_dir, ignore_errors=True)
    return 0


def _table(names, ops, data, run_dir, args):
    rows = [
        "| operation | C kernel | A ms (CPU) | B ms (CPU) | A x C | B x C | B/A CPU, median [min-max] | "
        "B/A x C, median [min-max] | CPU verdict | A vs B outputs |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for name in names:
        kern, n, nsteps, _ = ops[name]
        steps = nsteps(args.quick)
        per = {}
        errors = []
        for label in ("A", "B"):
            cpu, xc = [], []
            for res in data[label]:
                rec = res.get("ops", {}).get(name, {})
                if "error" in rec or "error" in res:
                    errors.append(f"{label}: {rec.get('error') or res.get('error')}")
                    cpu.append(None)
                    xc.append(None)
                    continue
                c = [v for v in res.get("c", {}).get(f"{kern}@{n}", []) if v]
                cpu.append(rec["cpu"])
                xc.append(rec["wall"] / (steps * statistics.mean(c) * 1e-9) if c else None)
            per[label] = (cpu, xc)
        if errors:
            rows.append(f"| {name} | {kern} {n}x{n} | | | | | | | | FAILED {errors[0]} |")
            continue
        (ca, xa), (cb, xb) = per["A"], per["B"]
        r_cpu = [b / a for a, b in zip(ca, cb, strict=True)]
        r_xc = [b / a for a, b in zip(xa, xb, strict=True) if a and b]
        med = statistics.median

        rows.append(f"| {name} | {kern} {n}x{n} | {1e3 * med(ca):.1f} | {1e3 * med(cb):.1f} | {_xs(xa)} | "
                    f"{_xs(xb)} | {_fmt_spread(r_cpu)} | {_fmt_spread(r_xc)} | {_verdict(r_cpu)} | "
                    f"{_compare(run_dir / 'outA.npz', run_dir / 'outB.npz', name)} |")  # fmt: skip
    return rows


def main(argv=None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", default="5dc34bd", help="revision A (default 5dc34bd, before the redesign)")
    ap.add_argument("--b", default="HEAD", help="revision B (default HEAD)")
    ap.add_argument("--rounds", type=int, default=None, help="A/B rounds (default 5, --quick 3)")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats per round (min kept; default 5)")
    ap.add_argument("--quick", action="store_true", help="3 rounds and shorter series")
    ap.add_argument("--only", default="", help="comma-separated substrings of operation names")
    ap.add_argument("--list", action="store_true", help="list the operations and exit")
    ap.add_argument("--workdir", default=str(Path(tempfile.gettempdir()) / "hemkit_ab"),
                    help="trees, numba caches and the C build (default $TMPDIR/hemkit_ab)")  # fmt: skip
    ap.add_argument("--clean", action="store_true", help="remove the work directory first")
    ap.add_argument("--keep", action="store_true", help="keep this run's JSON and outputs")
    ap.add_argument("--c-seconds", type=float, default=0.1, help="C reference: seconds per repeat")
    ap.add_argument("--numba-defaults", action="store_true",
                    help="do not set HEMKIT_PREFER_512=1 (each revision's own vector default)")  # fmt: skip
    ap.add_argument("--no-pin", dest="pin", action="store_false", help="do not pin workers to core 0")
    # worker-side (internal)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--ops", default="", help=argparse.SUPPRESS)
    ap.add_argument("--json", default="", help=argparse.SUPPRESS)
    ap.add_argument("--save", default="", help=argparse.SUPPRESS)
    ap.add_argument("--cref", default="", help=argparse.SUPPRESS)
    ap.add_argument("--warm", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(args)
    if args.list:
        for name, (kern, n, nsteps, _) in operations().items():
            print(f"{name:24s} C {kern} {n}x{n}, {nsteps(False)} nominal steps")
        return 0
    if args.rounds is None:
        args.rounds = 3 if args.quick else 5
    if args.rounds < 1 or args.repeats < 1:
        print("--rounds and --repeats must be >= 1", file=sys.stderr)
        return 2
    return parent(args)


if __name__ == "__main__":
    sys.exit(main())
