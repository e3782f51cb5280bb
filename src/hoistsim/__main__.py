"""``python -m hoistsim`` is the ``hoistsim`` command."""

from .app.cli import run

run()
