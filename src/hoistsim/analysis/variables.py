"""The one registry of output variables: name, dimensions, units and long name.

Every writer — the NetCDF of ``simulate``, its CSV, the stability and sweep datasets,
the reports — reads these declarations, so a variable is named and described once.
Adding an output variable is one line here plus the code that computes it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["Variable", "VARIABLES", "ENERGY_VARIABLES", "SUMMARY_VARIABLES", "DatasetSpec", "spec",
           "dataset", "attrs"]


@dataclass(frozen=True)
class Variable:
    """One output variable.

    Attributes
    ----------
    name : str
    dims : tuple of str
        Dimension names (``()`` for a scalar per case).
    units : str
        SI unit as written to NetCDF (``"1"`` dimensionless).
    long_name : str
    """

    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str


_T, _TM = ("time",), ("time", "mode")

_ALL = (
    # the coordinates
    Variable("time", _T, "s", "time"),
    Variable("mode", ("mode",), "1", "mode number"),
    Variable("above_mass", ("above_mass",), "m", "distance above the conveyance"),
    Variable("depth", ("depth",), "m", "fixed depth x"),
    Variable("xi", ("xi",), "1", "relative position x/l"),
    Variable("axis", ("axis",), "1", "horizontal axis: x the plane of the head sheave, y "
             "normal to it"),
    # the motion and the excitation
    Variable("length", _T, "m", "hoisting rope length l(t)"),
    Variable("velocity", _T, "m/s", "rope velocity dl/dt"),
    Variable("acceleration", _T, "m/s^2", "rope acceleration d2l/dt2"),
    Variable("jerk", _T, "m/s^3", "rope jerk d3l/dt3"),
    Variable("excitation", _T, "m", "head-sheave displacement e(t)"),
    # the response
    Variable("omega", _TM, "rad/s", "natural frequency of the frozen system (modified method)"),
    Variable("q", _TM, "m", "generalised coordinate q_i"),
    Variable("q_dot", _TM, "m/s", "rate of q_i"),
    Variable("mode_contribution", _TM, "m", "contribution U_i(l) q_i of each order to Y"),
    Variable("mass_displacement", _T, "m",
             "lateral displacement of the conveyance Y(t) = y(l(t), t), axis x (the plane "
             "of the head sheave)"),
    Variable("mass_displacement_y", _T, "m",
             "lateral displacement of the conveyance along axis y (normal to the plane of "
             "the head sheave)"),
    Variable("load_force", ("time", "axis"), "N", "lateral force on the conveyance"),
    Variable("displacement_above_mass", ("time", "above_mass"), "m",
             "rope displacement at x = l(t) - d"),
    Variable("displacement_at_depth", ("time", "depth"), "m", "rope displacement at a fixed depth"),
    Variable("field", ("time", "xi"), "m", "rope displacement y(x, t)"),
    Variable("mass_displacement_error", _T, "m",
             "estimated error of Y(t) from the time integration"),
    Variable("energy_balance_residual", _T, "1",
             "(E(t) - E(0) - integral of dE/dt - corner jumps) / max E"),
    Variable("accuracy_claimed", _T, "1",
             "1 where the run's error estimates cover the sample; 0 in the last 0.1 s of a "
             "run that ends at the guide anchors, where the guide spring grows without bound "
             "and no accuracy is claimed"),
    # the energy balance
    Variable("energy", _T, "J", "vibration energy E(t), Eq. (24)"),
    Variable("energy_kinetic_rope", _T, "J", "kinetic energy of the rope"),
    Variable("energy_strain_rope", _T, "J", "strain energy of the rope"),
    Variable("energy_kinetic_mass", _T, "J", "kinetic energy of conveyance and guide mass"),
    Variable("energy_guide_spring", _T, "J", "energy of the guide springs"),
    Variable("energy_rate", _T, "W", "dE/dt, corrected control-volume form"),
    Variable("energy_rate_top_flux", _T, "W", "dE/dt: flux at the head sheave"),
    Variable("energy_rate_jerk", _T, "W", "dE/dt: jerk term"),
    Variable("energy_rate_guide", _T, "W", "dE/dt: power of the time-varying guide stiffness"),
    Variable("energy_rate_loads", _T, "W", "dE/dt: power of the lateral loads"),
    Variable("energy_rate_numeric", _T, "W", "numerical derivative of E(t)"),
    Variable("energy_rate_paper", _T, "W", "dE/dt as printed, Eq. (29)"),
    Variable("energy_corner_jump", _T, "J",
             "jump of E where the acceleration jumps (jerk impulse)"),
    # natural frequencies along a motion
    Variable("omega_dot", _TM, "rad/s^2", "d omega / dt"),
    Variable("omega_ddot", _TM, "rad/s^3", "d2 omega / dt2"),
    # one number per case (sweeps, reports)
    Variable("max_mass_displacement", (), "m", "largest lateral displacement of the conveyance"),
    Variable("max_mass_displacement_y", (), "m",
             "largest displacement of the conveyance on axis y (0 without loads on it)"),
    Variable("time_of_max", (), "s", "time of the largest conveyance displacement"),
    Variable("length_at_max", (), "m", "rope length at the largest conveyance displacement"),
    Variable("max_rope_displacement", (), "m", "largest displacement of the followed rope points"),
    Variable("max_energy", (), "J", "largest vibration energy"),
    Variable("time_of_max_energy", (), "s", "time of the largest vibration energy"),
    Variable("n_crossings", (), "1", "number of resonance crossings"),
    Variable("first_crossing_time", (), "s", "time of the first resonance crossing"),
    Variable("first_crossing_length", (), "m", "rope length at the first resonance crossing"),
    Variable("stability_fraction_lowering", (), "1",
             "fraction of the descent with dE/dt < 0 (free)"),
    Variable("min_clearance_margin", (), "m",
             "least clearance margin clearance/safety_factor - sway over the depths ([shaft]; "
             "NaN without one)"),
    Variable("stability_fraction_hoisting", (), "1",
             "fraction of the ascent with dE/dt < 0 (free)"),
)

VARIABLES: dict[str, Variable] = {v.name: v for v in _ALL}

#: the energy variables, in the order the NetCDF file lists them
ENERGY_VARIABLES = tuple(n for n in VARIABLES if n.startswith("energy"))

#: the per-case summaries a sweep tabulates
SUMMARY_VARIABLES = (
    "max_mass_displacement", "time_of_max", "length_at_max", "max_rope_displacement",
    "max_energy", "n_crossings", "first_crossing_time", "first_crossing_length",
    "stability_fraction_lowering", "stability_fraction_hoisting", "min_clearance_margin",
    "max_mass_displacement_y",
)


def attrs(name: str) -> dict[str, str]:
    """``{"units": …, "long_name": …}`` of a registered variable."""
    v = VARIABLES[name]
    return {"units": v.units, "long_name": v.long_name}


@dataclass(frozen=True)
class DatasetSpec:
    """A dataset of registered variables before it is an ``xarray.Dataset``: what a NetCDF
    writer needs and no more (so that the CLI can write it without importing xarray, and
    xarray's import of dask with it: :func:`hoistsim.app.io.write_netcdf`).

    Attributes
    ----------
    data, coords : dict
        ``name -> (dims, array, attrs)``; every coordinate is a dimension coordinate.
    attrs : dict
        The global attributes.
    """

    data: dict
    coords: dict
    attrs: dict

    def to_xarray(self):
        """The ``xarray.Dataset``."""
        import xarray as xr

        return xr.Dataset(self.data, coords=self.coords, attrs=dict(self.attrs))


def spec(data: Mapping[str, np.ndarray], coords: Mapping[str, np.ndarray],
         attrs_: Mapping | None = None,
         dims: Mapping[str, tuple[str, ...]] | None = None) -> DatasetSpec:
    """The :class:`DatasetSpec` of registered variables (``dims`` overrides a variable's
    dimensions, e.g. to stack a ``direction`` in front)."""
    dims = dims or {}
    out = {n: (dims.get(n, VARIABLES[n].dims), np.asarray(x), attrs(n)) for n, x in data.items()}
    crd = {n: ((n,), np.asarray(x), attrs(n)) for n, x in coords.items()}
    return DatasetSpec(out, crd, dict(attrs_ or {}))


def dataset(data: Mapping[str, np.ndarray], coords: Mapping[str, np.ndarray],
            attrs_: Mapping | None = None, dims: Mapping[str, tuple[str, ...]] | None = None):
    """An ``xarray.Dataset`` of registered variables (:func:`spec`, as a dataset)."""
    return spec(data, coords, attrs_, dims).to_xarray()
