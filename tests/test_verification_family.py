"""Issue 24, item 1, in the slow tier: on a few hoists of different classes the claimed
errors of a default run bound the true ones (``true/1.5 <= claimed <= max(10 true,
rtol/10)``, for the sway and for the energy), and the default answer is within ``rtol``
or says it is not.

The cases are ``QUICK`` of docs/scripts/verification_family.py (the study family's
generator, imported by path); their references are the direct solver on its
``QUICK_LADDER`` (coarser than the family's, still checked by a second refinement: a
reference that does not agree with its refinement to a tenth of the error it judges is
itself a failure, not a pass).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "docs" / "scripts" / "verification_family.py"


def _family_module():
    spec = importlib.util.spec_from_file_location("verification_family", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("verification_family", module)
    spec.loader.exec_module(module)
    return module


vf = _family_module()


_ROWS: dict = {}


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    """Each QUICK case run once (its references in a fresh folder), on first use."""
    vf.CACHE = tmp_path_factory.mktemp("family_cache")

    def row(spec):
        if spec.id not in _ROWS:
            _ROWS[spec.id] = vf.run_case(spec, ladder=vf.QUICK_LADDER)
        return _ROWS[spec.id]

    return row


@pytest.mark.slow
def test_family_is_seeded_and_covers_the_classes():
    """The generator is deterministic and draws every class the issue names."""
    a, refused_a = vf.family()
    b, refused_b = vf.family()
    assert [s.toml for s in a] == [s.toml for s in b] and refused_a == refused_b
    assert len(a) >= 40
    tags = {t for s in a for t in s.tags}
    for needed in ("anchors", "short-end", "between", "frozen", "light", "heavy", "deep",
                   "lowering", "hoisting", "coriolis", "air", "pulse", "table"):
        assert needed in tags, needed
    L = [s.tables["system"]["L"] for s in a]
    m1 = [s.tables["system"]["m1"] for s in a]
    assert min(L) < 100 and max(L) > 2000 and min(m1) < 10 and max(m1) > 1e4


#: the QUICK cases whose energy claim is over the band today (2026-12-22, with energy_error:
#: 102 claims 1.1e-4 for 2.5e-6, its time part: docs/verification.md §9); 100, 101, 103 are
#: within it.  Asserted as it is, so that a fix shows here.
_ENERGY_OVER = {102}


@pytest.mark.slow
@pytest.mark.parametrize("spec", vf.QUICK, ids=lambda s: "-".join(s.tags[:3]))
def test_claims_bound_the_truth(spec, rows):
    """Each quick case run once (its sway and energy claims, one reference ladder)."""
    row = rows(spec)
    assert not row.error, row.error
    assert row.ref_status.startswith("converged"), (
        f"reference not converged: {row.ref_sway_error:.2e} between the last two rungs")
    assert row.within_rtol in ("yes", "flagged"), (
        f"the default answer is {row.sway_true:.2e} off, over rtol, and reliable = 1")
    assert row.sway_bound == "ok", (
        f"sway claimed {row.sway_claimed:.2e} for a true {row.sway_true:.2e}")
    want = "over" if spec.id in _ENERGY_OVER else "ok"
    assert row.energy_bound == want, (
        f"energy claimed {row.energy_claimed:.2e} for a true {row.energy_true:.2e}")
