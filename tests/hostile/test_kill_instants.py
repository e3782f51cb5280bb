"""SIGINT/SIGTERM at random instants: the outputs are complete or absent, no temporaries.

By default 2 instants per command and signal (fast); ``HOISTSIM_KILL_INSTANTS=20`` runs the
issue's 20 (and ``paper`` as well, which takes longer).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import time

import pytest

from ._support import SLOW, TINY, group_reaped, temporaries, write_case
from .test_faults import MEDIUM, SIGNAL_CASE_OF, SIGNAL_RUNS

pytestmark = [pytest.mark.hostile, pytest.mark.signals]

N = int(os.environ.get("HOISTSIM_KILL_INSTANTS", "2"))
RUNS = dict(SIGNAL_RUNS)
if N > 2:
    RUNS["paper"] = (["paper", "--out", "o/paper", "--no-progress"], ["o/paper/report.html"])
SPAN = {"simulate": 4.0, "report": 8.0, "sweep": 8.0, "paper": 30.0, "clearance": 6.0,
        "design": 8.0}
_rng = random.Random(12)
CASES = [(cmd, sig, round(_rng.uniform(0.3, SPAN[cmd]), 2))
         for cmd in RUNS for sig in (signal.SIGINT, signal.SIGTERM) for _ in range(N)]


@pytest.mark.parametrize("cmd, sig, delay", CASES,
                         ids=[f"{c}-{s.name}-{d}s" for c, s, d in CASES])
def test_random_instant(hoistsim_cmd, tmp_path, cmd, sig, delay):
    write_case(tmp_path / "case.toml", MEDIUM if cmd in ("simulate", "report") else
               SIGNAL_CASE_OF.get(cmd, SLOW if cmd == "paper" else TINY))
    (tmp_path / "o").mkdir()
    args, outputs = RUNS[cmd]
    proc = subprocess.Popen(hoistsim_cmd + args, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    with group_reaped(proc):
        time.sleep(delay)
        if proc.poll() is None:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=90)
    present = [o for o in outputs if (tmp_path / o).exists()]
    assert present in ([], outputs), f"partial output: {present} (exit {proc.returncode})"
    assert not temporaries(tmp_path / "o"), temporaries(tmp_path / "o")
    assert "Traceback" not in err, err[-2000:]
    if not present:
        assert proc.returncode in (130, 143), (proc.returncode, err[-500:])
