"""Shared fixtures: the paper's hoist and a very different, deep and heavy one."""

from pathlib import Path

import pytest

from hoistsim import Hoist

ROOT = Path(__file__).resolve().parents[1]
PAPER_TOML = ROOT / "examples" / "paper.toml"


@pytest.fixture
def paper_hoist() -> Hoist:
    return Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)


@pytest.fixture
def deep_hoist() -> Hoist:
    """A deep skip hoist: heavy rope and payload, stiff exact guide stiffness."""
    return Hoist(rho1=8.5, rho2=4.0, m1=12000.0, L=1200.0, T0=2.0e5, guide_stiffness="exact")
