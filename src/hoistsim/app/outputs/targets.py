"""What an output is: its kind and suffixes, its target, the marks hoistsim leaves.

The leaf of :mod:`hoistsim.app.outputs`: :mod:`.existing`, :mod:`.plan` and
:mod:`.writers` import it; it imports none of them (nor numpy).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["MARKER", "PLOT_SUFFIXES", "SUFFIXES", "Target", "creator_of"]

#: the marker file of a store hoistsim wrote (informative only: authorship is proven by the
#: ledger, :mod:`.ledger`, never by a file's content)
MARKER = ".hoistsim"
#: plot formats (matplotlib writes them and records ``Creator`` metadata in each); a static
#: tuple so that the CLI checks suffixes without importing matplotlib
PLOT_SUFFIXES = (".png", ".svg", ".pdf", ".eps", ".ps")
#: kind -> the suffixes it may have
SUFFIXES = {"csv": (".csv",), "nc": (".nc",), "zarr": (".zarr",), "plot": PLOT_SUFFIXES}


def creator_of(command: str) -> str:
    """The ``Creator`` metadata of the plots ``hoistsim <command>`` writes."""
    return f"hoistsim {command}"


@dataclass
class Target:
    option: str
    path: Path
    kind: str  # csv | nc | plot | zarr | folder
    header: object = None  # csv: our header line, or a predicate of the line
    names: list[str] = field(default_factory=list)  # folder: the files written into it
    replace_ok: bool = False
    given: str = ""  # the path as the user wrote it (for the messages)
    home: Path | None = None  # the folder its staging folder is in (set by _stage_dir)
    #: an existing folder: the files a commit wrote into it (None: the folder is new)
    written: list[str] | None = None

    def shown(self, name: str | None = None) -> str:
        return self.given if name is None else os.path.join(self.given, name)
