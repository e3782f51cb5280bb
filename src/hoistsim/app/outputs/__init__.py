"""A command's outputs: declared, checked, staged, written atomically, committed together.

* :mod:`.targets` -- what an output is (:class:`Target`, its kinds and suffixes) and the
  marks hoistsim leaves (the folder marker :data:`MARKER`, the plots' ``Creator``); the
  leaf, imported by the three others;
* :mod:`.existing` -- what is already at an output path, found without harm, and whether
  it is an earlier result of hoistsim;
* :mod:`.plan` -- the transaction (:class:`Outputs`): every check before the command
  computes, the staging folders, the commit by renames;
* :mod:`.writers` -- the atomic writers of CSV, NetCDF, tables and Zarr stores.

``targets <- existing <- plan`` and ``targets <- writers``: no module imports one that
imports it.
"""

from .plan import Outputs
from .targets import MARKER, PLOT_SUFFIXES, SUFFIXES
from .writers import atomic_path, write_csv, write_netcdf, write_table, write_zarr

__all__ = ["MARKER", "PLOT_SUFFIXES", "SUFFIXES", "Outputs", "atomic_path", "write_csv",
           "write_netcdf", "write_table", "write_zarr"]
