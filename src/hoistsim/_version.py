"""The installed version of hoistsim (one place, imported by every module that records it)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("hoistsim")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = ["__version__"]
