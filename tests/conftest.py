"""Shared fixtures: the paper's hoist and a very different, deep and heavy one."""

import contextlib
import os
import tempfile
from pathlib import Path

import pytest

from hoistsim import Hoist

# the ledger of what hoistsim wrote (docs/reliability.md §1.1): the suite's own, never the
# user's (each xdist worker and the CLI children it starts share this process's)
os.environ.setdefault("HOISTSIM_STATE_DIR", tempfile.mkdtemp(prefix="hoistsim-state-"))

ROOT = Path(__file__).resolve().parents[1]
# the paper's case at its own 20 modes (what most tests were measured on; the shipped
# examples/paper.toml is the same case at the defaults)
PAPER_TOML = ROOT / "examples" / "paper_20_modes.toml"

#: the last 65 m of the paper's descent to the guide anchors, as a case file (no [solver]):
#: where the truncation in modes and the stiff conveyance mode concentrate
ANCHOR_TOML = """\
[system]
rho1 = 1.8
rho2 = 1.0
m1 = 530.0
L = 395.0
T0 = 3.0e4
[motion]
profile = "trapezoidal"
l_start = 330.0
l_end = 395.0
v_max = 6.0
a_max = 0.75
[excitation]
kind = "sine"
amplitude = 0.02
frequency = 3.141592653589793
"""


@pytest.fixture
def paper_hoist() -> Hoist:
    return Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)


@pytest.fixture
def deep_hoist() -> Hoist:
    """A deep skip hoist: heavy rope and payload, stiff exact guide stiffness."""
    return Hoist(rho1=8.5, rho2=4.0, m1=12000.0, L=1200.0, T0=2.0e5, guide_stiffness="exact")


@contextlib.contextmanager
def local_client(n_workers: int):
    """A dask.distributed client on ``n_workers`` local single-thread worker processes
    (the sweep tests' engine; each test module keeps one for its duration)."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    c = Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()
