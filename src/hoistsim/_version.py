"""The version of hoistsim: the one place it is written (``pyproject.toml`` reads it from
here, so the installed metadata and ``hoistsim.__version__`` cannot disagree; reading it
back through importlib.metadata cost 20 ms of every command's start-up)."""

__version__ = "0.13.0"

__all__ = ["__version__"]
