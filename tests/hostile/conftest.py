"""The only place that touches the package under test.

Every test reaches hoistsim through two fixtures:

* ``cli_main`` -- the click group object (``hoistsim.app.cli.main``);
* ``hoistsim_cmd`` -- the argv prefix that runs the CLI in a fresh process.

If the package is restructured, only this file changes.
"""

from __future__ import annotations

import os
import sys

import pytest

# keep BLAS single-threaded: the corpus runs on 2 cores, many children are forked
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

HOISTSIM_CMD = [sys.executable, "-m", "hoistsim"]


def _load_main():
    from hoistsim.app.cli import main

    return main


@pytest.fixture(scope="session")
def cli_main():
    """The click group of the ``hoistsim`` command line."""
    main = _load_main()
    _warm_up(main)
    return main


@pytest.fixture(scope="session")
def hoistsim_cmd():
    """argv prefix that runs ``hoistsim`` in a subprocess (PYTHONPATH is inherited)."""
    return list(HOISTSIM_CMD)


def _warm_up(main) -> None:
    """Import the heavy libraries (matplotlib, xarray, netCDF4) once in the parent, so that
    each forked child starts warm and the corpus stays fast."""
    import tempfile

    from click.testing import CliRunner

    from ._support import TINY, write_case

    with tempfile.TemporaryDirectory() as d:
        case = write_case(os.path.join(d, "c.toml"), TINY)
        runner = CliRunner()
        runner.invoke(main, ["profile", case, "--out", os.path.join(d, "p.csv"),
                             "--plot", os.path.join(d, "p.png")])
        runner.invoke(main, ["simulate", case, "--out", os.path.join(d, "r.nc")])
