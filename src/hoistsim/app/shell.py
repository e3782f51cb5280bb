"""The ``hoistsim`` command group and what every command shares: the error guard, the
exit statuses, option help read from the settings' declarations."""

from __future__ import annotations

import functools
import sys

import click

from .._version import __version__
from ..errors import HoistsimError, ParameterError, SolverError
from ..solvers.settings import SolverSettings

#: the frequency methods (analysis.frequencies.METHODS), listed here so that --help imports
#: no numerics; a test checks that the two agree
FREQUENCY_METHODS = ("modified", "constant", "exact", "numerical")
_SOLVER_KEYS = SolverSettings.keys()


def _key_help(name: str) -> str:
    """The help of a ``[solver]`` key, from its declaration."""
    return _SOLVER_KEYS[name].describe().replace("; default None", "")


def warn(warnings, prefix: str = "") -> None:
    """Print each warning of a result on stderr, one line each."""
    for w in warnings:
        click.echo(f"hoistsim: warning: {prefix}{w}", err=True)


def _fail(message: str, status: int) -> None:
    click.echo(f"hoistsim: error: {message}", err=True)
    sys.exit(status)


def _guarded(fn):
    """Turn hoistsim's own errors into a message and an exit status, never a traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ParameterError as err:
            _fail(str(err), 2)
        except SolverError as err:
            _fail(str(err), 1)
        except HoistsimError as err:
            _fail(str(err), 1)
        except KeyboardInterrupt:
            _fail("interrupted; no output file was written", 130)

    return wrapper


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="hoistsim")
def main() -> None:
    """Lateral (sway) dynamics of cable-guided hoists with time-varying rope length.

    Every quantity is in SI units: lengths [m], times [s], frequencies [rad/s],
    masses [kg], forces [N]. A case file (TOML) describes the hoist; see
    examples/paper.toml. Bad input exits with status 2 and a message naming the key.
    """
