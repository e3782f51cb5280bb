"""Benchmark (on demand, not a test): where a command's time goes, by version.

    python benchmarks/profile_table.py [--work /tmp/hoistsim-bench] [--versions ac24f53,now]

Runs each command once under ``cProfile`` in each version's venv (made by
``benchmarks/design_loop.py --setup``) and prints, per version, the cumulative time of the
parts of the run (they nest: the truncation estimate is a second modal run inside
``simulate``; "outside the command" is start-up and imports).  Profiling slows the Python
parts more than the compiled ones; compare the columns, not the absolute times with
``design_loop.py``'s.
"""

from __future__ import annotations

import argparse
import pstats
import re
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: part -> (file suffix, function) whose cumulative time it is (the first found counts)
PARTS = {
    "the command": [("app/cli_response.py", "simulate_cmd"),
                    ("app/cli_clearance.py", "clearance_cmd")],
    "simulate (all runs)": [("analysis/simulation.py", "simulate"),
                            ("analysis/response.py", "simulate")],
    "modal integration": [("solvers/modal/solver.py", "integrate")],
    "  of which the truncation run": [("solvers/modal/solver.py", "_truncation")],
    "  of which M, C, K from the table": [("solvers/modal/matrix_table.py", "system")],
    "direct integration": [("solvers/direct/solver.py", "integrate")],
    "stage solves and step maps": [("integrators/_collocation_maps.py", "step_maps")],
    "energy terms": [("solvers/modal/solver.py", "energy_terms"),
                     ("solvers/direct/solver.py", "energy_terms")],
    "frozen frequencies ω(t)": [("model/spectrum.py", "modified_frequencies")],
    "guide compliance": [("model/hoist.py", "guide_compliance")],
    "projection on the true modes": [("model/modes.py", "project")],
    "writing the outputs": [("outputs/writers.py", "write_netcdf"), ("app/io.py",
                                                                      "write_netcdf"),
                            ("outputs/writers.py", "write_csv"), ("app/io.py", "write_csv")],
}


def _paper_defaults(tmp: Path) -> Path:
    text = re.sub(r"(?ms)^\[solver\].*?(?=^\[|\Z)", "", (EXAMPLES / "paper.toml").read_text())
    path = tmp / "paper_defaults.toml"
    path.write_text(text)
    return path


def profile(python: str, args: list[str], out: Path) -> dict[str, float]:
    subprocess.run([python, "-m", "cProfile", "-o", str(out), "-m", "hoistsim", *args],
                   capture_output=True, check=False)
    st = pstats.Stats(str(out))
    total = max(v[3] for v in st.stats.values())
    rows = {"whole process": total}
    for part, places in PARTS.items():
        rows[part] = sum(v[3] for (file, _, name), v in st.stats.items()
                         if any(file.endswith(f) and name == n for f, n in places))
    rows["outside the command"] = total - rows["the command"]
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "hoistsim-bench")
    ap.add_argument("--versions", default="ac24f53,now")
    args = ap.parse_args()
    names = args.versions.split(",")
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        commands = {
            "paper at defaults": ["simulate", str(_paper_defaults(tmp)), "--out",
                                  str(tmp / "r.nc"), "--no-progress", "--overwrite"],
            "deep-shaft clearance": ["clearance", str(EXAMPLES / "deep_shaft.toml"), "--out",
                                     str(tmp / "c.csv"), "--no-progress", "--overwrite"],
        }
        for what, cmd in commands.items():
            cols = {n: profile(str(args.work / f"venv-{n}" / "bin" / "python"), cmd,
                               tmp / f"{n}.prof") for n in names}
            print(f"\n{what} (cumulative seconds under cProfile)\n")
            print("| part | " + " | ".join(names) + " |")
            print("|---|" + "---|" * len(names))
            for part in cols[names[0]]:
                print(f"| {part} | " + " | ".join(f"{cols[n][part]:.2f}" for n in names) + " |")


if __name__ == "__main__":
    main()
