"""An output variable is one declaration in ``analysis/variables.py`` plus its value in
``SimulationResult.to_spec`` (docs/architecture.md, "How to add an output variable"): the
NetCDF of ``hoistsim simulate`` then carries it with its units and long name."""

import numpy as np
import xarray as xr
from click.testing import CliRunner

from hoistsim.analysis import simulation, variables
from hoistsim.app.cli import main

from .test_solver_plugins import SHORT


def test_a_declared_variable_reaches_the_netcdf(tmp_path, monkeypatch):
    monkeypatch.setitem(variables.VARIABLES, "mass_velocity", variables.Variable(
        "mass_velocity", ("time",), "m s-1", "lateral velocity of the conveyance"))
    to_spec = simulation.SimulationResult.to_spec

    def with_velocity(self):
        spec = to_spec(self)
        extra = variables.spec({"mass_velocity": np.gradient(self.mass_displacement,
                                                              self.time)}, {})
        return variables.DatasetSpec({**spec.data, **extra.data}, spec.coords, spec.attrs)

    monkeypatch.setattr(simulation.SimulationResult, "to_spec", with_velocity)
    (tmp_path / "c.toml").write_text(SHORT)
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out) as ds:
        v = ds["mass_velocity"]
        assert v.attrs == {"units": "m s-1", "long_name": "lateral velocity of the conveyance"}
        assert v.dims == ("time",)
        # it is the rate of the written Y: the central difference of the file's own column
        Y, t = ds["mass_displacement"].values, ds["time"].values
        assert np.allclose(v.values, np.gradient(Y, t), rtol=0, atol=1e-12)
        assert np.abs(v.values).max() > 1e-3  # the sine at the head sheave sways it
