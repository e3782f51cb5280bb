"""The progress bar of a long run (tqdm on stderr, only on a terminal unless asked)."""

from __future__ import annotations

import sys

__all__ = ["progress_bar"]


def progress_bar(total: int, enabled: bool | None, desc: str):
    """A tqdm bar on a terminal (stderr), nothing when piped; returns ``(update, close)``."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="step", file=sys.stderr, leave=False)

    def update(n_done: int) -> None:
        bar.update(n_done - bar.n)

    return update, bar.close
