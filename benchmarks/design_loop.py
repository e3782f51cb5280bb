"""Benchmark (on demand, not a test): the designer's loop against earlier versions.

    python benchmarks/design_loop.py --setup            # once: worktrees and venvs
    python benchmarks/design_loop.py [--parts paper,clearance,map,design] [--repeat N]

Runs, side by side in one run, each version installed in its own virtual environment
(``--work``, default ``/tmp/hoistsim-bench``; made by ``--setup`` from this repository):

* ``v0.1.0`` — commit 52d8a58, the end of the first day (version 0.1.0: Newmark-β on a
  fixed basis, no error control);
* ``ac24f53`` — the main branch before the renovation of issue #22;
* ``now`` — this checkout.

Parts (wall times are best of ``--repeat`` whole-command runs, in seconds):

``paper``
    The paper's case at defaults (its case file without ``[solver]``) at rtol 1e-3, 1e-4
    and 1e-6, with the error of max over t of |Y − Y_ref| / max|Y_ref| against a converged
    direct solution (made once by ``now``: 36 elements of order 8 at rtol 1e-9); v0.1.0,
    which has no rtol, at its settings of comparable accuracy (modes, dt).
``clearance``
    ``hoistsim clearance examples/deep_shaft.toml``: the verdict and the least margin.
``map``
    The 25-case clearance map of docs/scripts/clearance_map.py on 1 and 2 workers
    (``ac24f53`` has no ``--summaries``: its sweep runs every summary, as it had to; it is
    timed on the first 4 cases and the rate given per case, ``--old-map-cases``).
``sweep``
    A sweep of the paper's case at defaults with every summary variable (simulate, the
    energy, both stability runs: the self-check on), 4 cases of ``system.T0`` on 1 worker,
    in cases per second, ``ac24f53`` against ``now``.
``design``
    ``hoistsim design examples/deep_shaft.toml --find guides.T0 --keep
    "min_clearance_margin >= 0" --tol 1000`` (``now`` only: the earlier versions have no
    inverse design).

The table is printed in Markdown for docs/performance.md.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: name -> the commit it is built from (None: this checkout)
VERSIONS = {"v0.1.0": "52d8a58", "ac24f53": "ac24f53", "now": None}
#: v0.1.0's settings of comparable accuracy: (modes, dt [s])
V010_SETTINGS = ((20, 0.01), (40, 0.0025), (40, 0.001))
RTOLS = (1e-3, 1e-4, 1e-6)


# ----------------------------------------------------------------------------
# set-up: a worktree and a venv per version
# ----------------------------------------------------------------------------
def setup(work: Path) -> None:
    work.mkdir(parents=True, exist_ok=True)
    for name, commit in VERSIONS.items():
        src = ROOT if commit is None else work / f"src-{name}"
        if commit is not None and not src.exists():
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(src),
                            commit], check=True)
        env = work / f"venv-{name}"
        if not env.exists():
            subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(env)],
                           check=True)
            subprocess.run([str(env / "bin" / "python"), "-m", "pip", "install", "-q",
                            "--no-deps", "-e", str(src)], check=True)
        print(f"{name}: {python_of(work, name)} -> {where(work, name)}")


def python_of(work: Path, name: str) -> str:
    return str(work / f"venv-{name}" / "bin" / "python")


def where(work: Path, name: str) -> str:
    out = subprocess.run([python_of(work, name), "-c", "import hoistsim; print(hoistsim.__file__)"],
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


def command(work: Path, name: str) -> list[str]:
    """The ``hoistsim`` of a version (v0.1.0's entry point is ``hoistsim.cli:main``)."""
    py = python_of(work, name)
    if name == "v0.1.0":
        return [py, "-c", "import sys; from hoistsim.cli import main; sys.exit(main())"]
    return [py, "-m", "hoistsim"]


def timed(cmd: list[str], repeat: int, ok=(0,)) -> tuple[float, str]:
    """Best wall time [s] of ``repeat`` runs, and the last run's stderr + stdout."""
    best, text = float("inf"), ""
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        text = r.stderr + r.stdout
        if r.returncode not in ok:
            raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{text[-2000:]}")
        best = min(best, dt)
    return best, text


# ----------------------------------------------------------------------------
# the parts
# ----------------------------------------------------------------------------
def _paper_case(tmp: Path, solver: str = "") -> Path:
    text = (EXAMPLES / "paper.toml").read_text()
    text = re.sub(r"(?ms)^\[solver\].*?(?=^\[|\Z)", "", text)
    path = tmp / f"paper_{abs(hash(solver))}.toml"
    path.write_text(text + ("\n[solver]\n" + solver + "\n" if solver else ""))
    return path


def _error(path: Path, ref: Path) -> float:
    import numpy as np
    import xarray as xr

    with xr.open_dataset(ref) as r, xr.open_dataset(path) as d:
        t_ref, y_ref = r["time"].values, r["mass_displacement"].values
        y = np.interp(t_ref, d["time"].values, d["mass_displacement"].values)
    return float(np.max(np.abs(y - y_ref)) / np.max(np.abs(y_ref)))


def paper(work: Path, tmp: Path, repeat: int) -> list[tuple]:
    ref = work / "paper_reference.nc"
    if not ref.exists():
        case = _paper_case(tmp, 'method = "direct"\nelements = 36\norder = 8\nrtol = 1e-9')
        subprocess.run(command(work, "now") + ["simulate", str(case), "--out", str(ref),
                                               "--no-progress"], check=True)
    rows = []
    for modes, dt in V010_SETTINGS:
        case = _paper_case(tmp, f"modes = {modes}\ndt = {dt}")
        out = tmp / f"v010_{modes}_{dt}.nc"
        t, _ = timed(command(work, "v0.1.0") + ["simulate", str(case), "--out", str(out)],
                     repeat)
        rows.append(("v0.1.0", f"{modes} modes, dt {dt} s", t, _error(out, ref)))
    for name in ("ac24f53", "now"):
        for rtol in RTOLS:
            case = _paper_case(tmp, f"rtol = {rtol}")
            out = tmp / f"{name}_{rtol}.nc"
            t, _ = timed(command(work, name) + ["simulate", str(case), "--out", str(out),
                                                "--no-progress", "--overwrite"], repeat)
            rows.append((name, f"defaults, rtol {rtol:g}", t, _error(out, ref)))
    return rows


def clearance(work: Path, tmp: Path, repeat: int) -> list[tuple]:
    rows = []
    for name in ("ac24f53", "now"):
        out = tmp / f"clear_{name}.csv"
        t, text = timed(command(work, name) + ["clearance", str(EXAMPLES / "deep_shaft.toml"),
                                               "--out", str(out), "--no-progress",
                                               "--overwrite"], repeat, ok=(0, 1))
        verdict = [line for line in text.splitlines() if line.startswith("clearances")]
        rows.append((name, "deep shaft", t, verdict[-1] if verdict else text[-200:]))
    return rows


def _map_cmd(work: Path, name: str, out: Path, workers: int, v_max: str) -> list[str]:
    cmd = command(work, name) + ["sweep", str(EXAMPLES / "deep_shaft_slack.toml"),
                                 "--vary", "guides.T0=2e4:2e5:5", "--vary",
                                 f"motion.v_max={v_max}", "--out", str(out),
                                 "--workers", str(workers), "--no-progress", "--overwrite"]
    return cmd + (["--summaries", "min_clearance_margin"] if name == "now" else [])


def clearance_map(work: Path, tmp: Path, old_cases: int) -> list[tuple]:
    rows = []
    for workers in (1, 2):
        out = tmp / f"map_now_{workers}.nc"
        shutil.rmtree(str(out) + ".parts", ignore_errors=True)
        t, _ = timed(_map_cmd(work, "now", out, workers, "6:16:5"), 1)
        rows.append(("now", f"25 cases, {workers} worker(s)", t, f"{25 / t:.3g} cases/s"))
    if old_cases:
        n_v = max(1, old_cases // 5)
        out = tmp / "map_old.nc"
        t, _ = timed(_map_cmd(work, "ac24f53", out, 2, f"6:16:{n_v}" if n_v > 1 else "6"), 1)
        n = 5 * n_v
        rows.append(("ac24f53", f"{n} of the 25 cases, 2 workers", t,
                     f"{n / t:.3g} cases/s: 25 cases ≈ {25 * t / n:.0f} s"))
    return rows


def paper_sweep(work: Path, tmp: Path) -> list[tuple]:
    rows = []
    case = _paper_case(tmp)
    for name in ("ac24f53", "now"):
        out = tmp / f"sweep_{name}.nc"
        shutil.rmtree(str(out) + ".parts", ignore_errors=True)
        t, _ = timed(command(work, name) + ["sweep", str(case), "--vary",
                                            "system.T0=2e4:5e4:4", "--out", str(out),
                                            "--workers", "1", "--no-progress",
                                            "--overwrite"], 1)
        rows.append((name, "paper sweep, 4 cases, 1 worker", t, f"{4 / t:.3g} cases/s"))
    return rows


def design(work: Path, tmp: Path) -> list[tuple]:
    out = tmp / "design.csv"
    t, text = timed(command(work, "now") + [
        "design", str(EXAMPLES / "deep_shaft.toml"), "--find", "guides.T0", "--keep",
        "min_clearance_margin >= 0", "--tol", "1000", "--out", str(out), "--no-progress",
        "--overwrite"], 1, ok=(0, 1))
    runs = max(0, len(out.read_text().splitlines()) - 1) if out.exists() else 0
    answer = [line for line in text.splitlines() if "guides.T0" in line]
    return [("now", f"design, {runs} trial runs", t, answer[-1] if answer else text[-200:])]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "hoistsim-bench")
    ap.add_argument("--setup", action="store_true", help="make the worktrees and venvs")
    ap.add_argument("--parts", default="paper,clearance,map,sweep,design")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--old-map-cases", type=int, default=5,
                    help="cases of the map timed on ac24f53 (a multiple of 5; 0: none)")
    args = ap.parse_args()
    if args.setup:
        setup(args.work)
        return
    parts = set(args.parts.split(","))
    rows: list[tuple] = []
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        if "paper" in parts:
            rows += paper(args.work, tmp, args.repeat)
        if "clearance" in parts:
            rows += clearance(args.work, tmp, args.repeat)
        if "map" in parts:
            rows += clearance_map(args.work, tmp, args.old_map_cases)
        if "sweep" in parts:
            rows += paper_sweep(args.work, tmp)
        if "design" in parts:
            rows += design(args.work, tmp)
    print(f"\n{os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.2f} at the end\n")
    print("| version | what | wall [s] | error of max\\|Y\\| / result |\n|---|---|---|---|")
    for name, what, t, result in rows:
        shown = f"{result:.2e}" if isinstance(result, float) else result
        print(f"| {name} | {what} | {t:.2f} | {shown} |")


if __name__ == "__main__":
    main()
