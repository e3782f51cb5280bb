"""``python -m hoistsim`` is the ``hoistsim`` command."""

from .app.cli import main

main(prog_name="hoistsim")
