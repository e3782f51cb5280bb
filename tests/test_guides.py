"""Guide-rope layouts, ``[guides]`` (docs/loads.md §6): the ropes are springs in parallel at
the conveyance, summed per rope in either law; the rule of thumb for the softest depth."""

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main
from hoistsim.model.guides import GuideLayout
from hoistsim.model.jet import Jet

G = 9.81
PAPER = dict(rho1=1.8, m1=530.0, L=395.0)


def _ke_rope(law, T0, rho2, L, l):
    """One rope's lateral stiffness [N/m] written out independently of the package."""
    q = rho2 * G
    if law == "paper":
        return (T0 + q * L) / l + T0 / (L - l)
    upper = np.log1p(q * l / (T0 + q * (L - l))) / q  # ∫_0^l dz / T2
    lower = np.log1p(q * (L - l) / T0) / q  # ∫_l^L dz / T2
    return 1.0 / upper + 1.0 / lower


@pytest.mark.parametrize("law", ["paper", "exact"])
def test_detuned_ropes_are_springs_in_parallel(law):
    T0, rho2 = (2.0e4, 2.6e4, 3.1e4, 3.9e4), (0.8, 1.0, 1.2, 1.0)
    h = hs.Hoist(**PAPER, guide_stiffness=law, guides=GuideLayout(count=4, T0=T0, rho2=rho2))
    l = np.array([0.5, 10.0, 120.0, 203.5, 390.0, 394.999])
    k = sum(_ke_rope(law, t, r, 395.0, l) for t, r in zip(T0, rho2, strict=True))
    np.testing.assert_allclose(1.0 / h.guide_compliance(l), k, rtol=1e-13)
    assert h.me == pytest.approx(sum(rho2) * 395.0 / 3.0, rel=1e-15)
    assert h.guide_compliance(np.array([395.0]))[0] == 0.0  # pinned at the anchor


@pytest.mark.parametrize("law", ["paper", "exact"])
def test_equal_ropes_among_others_count_each(law):
    """Ropes alike are summed once times their count (model/guides.py): a layout of two
    pairs and a lone rope is still the sum of its five springs, value and rates."""
    T0, rho2 = (2e4, 3e4, 2e4, 3e4, 2.5e4), (1.0, 1.2, 1.0, 1.2, 1.0)
    h = hs.Hoist(**PAPER, guide_stiffness=law, guides=GuideLayout(count=5, T0=T0, rho2=rho2))
    l = np.array([0.5, 10.0, 203.5, 394.999])
    k = sum(_ke_rope(law, t, r, 395.0, l) for t, r in zip(T0, rho2, strict=True))
    np.testing.assert_allclose(1.0 / h.guide_compliance(l), k, rtol=1e-13)


@pytest.mark.parametrize("law", ["paper", "exact"])
def test_the_two_rope_shorthand_is_a_layout_of_two(law):
    short = hs.Hoist(**PAPER, rho2=1.0, T0=3e4, guide_stiffness=law)
    layout = hs.Hoist(**PAPER, guide_stiffness=law, guides=GuideLayout(T0=3e4, rho2=1.0))
    l = np.linspace(1.0, 395.0, 50)
    np.testing.assert_array_equal(short.guide_compliance(l), layout.guide_compliance(l))
    assert short.me == pytest.approx(2.0 / 3.0 * 395.0, rel=1e-15) and short.guide_count == 2


@pytest.mark.parametrize("law", ["paper", "exact"])
def test_four_ropes_equal_two_of_double_tension_and_density(law):
    """Doubling T0 and rho2 doubles T2(z) and so each rope's stiffness, in both laws."""
    four = hs.Hoist(**PAPER, guide_stiffness=law, guides=GuideLayout(count=4, T0=3e4, rho2=1.0))
    two = hs.Hoist(**PAPER, guide_stiffness=law, T0=6e4, rho2=2.0)
    l = np.linspace(1.0, 394.0, 40)
    np.testing.assert_allclose(four.guide_compliance(l), two.guide_compliance(l), rtol=1e-13)
    assert four.me == pytest.approx(two.me, rel=1e-15)


@pytest.mark.parametrize("law", ["paper", "exact"])
def test_compliance_time_derivatives_hold_up_to_the_anchor(law):
    """The jets of w(l(t)) match finite differences, and stay finite at l = L (where the
    summed form has no pole: w ≈ (L − l)/ΣT0)."""
    h = hs.Hoist(**PAPER, guide_stiffness=law,
                 guides=GuideLayout(count=3, T0=(2e4, 3e4, 4e4), rho2=(1.0, 1.5, 0.7)))
    v, a, t0 = 2.0, 0.3, 0.0
    for l0 in (50.0, 250.0, 394.0):
        def w(t, l0=l0):
            return h.guide_compliance(np.array([l0 + v * t + 0.5 * a * t * t]))[0]
        d = 1e-3
        jet = h.guide_compliance(Jet(np.array([l0]), np.array([v]), np.array([a])))
        assert jet.f1[0] == pytest.approx((w(d) - w(-d)) / (2 * d), rel=1e-6)
        assert jet.f2[0] == pytest.approx((w(d) - 2 * w(t0) + w(-d)) / d**2, rel=1e-3)
    at_L = h.guide_compliance(Jet(np.array([395.0]), np.array([-v]), np.array([a])))
    assert at_L.f[0] == 0.0 and np.isfinite(at_L.f1[0]) and np.isfinite(at_L.f2[0])
    assert at_L.f1[0] == pytest.approx(v / 9e4, rel=1e-12)  # d/dt (L − l)/ΣT0


def test_rule_of_thumb_softest_depth_and_stiffness():
    """Paper law: k_g = A/l + B/(L − l) is least at l* = L√A/(√A + √B) with
    k_min = (√A + √B)²/L (docs/loads.md (6.2)); the exact law of identical ropes has the
    same l* and k_min = n · 4 ρ2 g / ln(T_top/T0)."""
    L, n, T0, rho2 = 2000.0, 4, 2.0e5, 6.0
    l = np.linspace(1.0, L - 1.0, 400001)
    A, B = n * (T0 + rho2 * G * L), n * T0
    l_star = L * np.sqrt(A) / (np.sqrt(A) + np.sqrt(B))
    for law, k_min in (("paper", (np.sqrt(A) + np.sqrt(B)) ** 2 / L),
                       ("exact", n * 4 * rho2 * G / np.log((T0 + rho2 * G * L) / T0))):
        h = hs.Hoist(rho1=8.5, m1=3e4, L=L, guide_stiffness=law,
                     guides=GuideLayout(count=n, T0=T0, rho2=rho2))
        k = 1.0 / h.guide_compliance(l)
        assert l[np.argmin(k)] == pytest.approx(l_star, abs=0.01)
        assert k.min() == pytest.approx(k_min, rel=1e-9)


def test_a_layout_changes_the_frequencies_as_its_sums_do():
    """The conveyance-dominated frequencies of 4 ropes of T0 equal those of 2 ropes of 2 T0
    and 2 rho2 (the same sums) — through the exact (Bessel) solution."""
    four = hs.Hoist(**PAPER, guides=GuideLayout(count=4, T0=1.5e4, rho2=0.5))
    two = hs.Hoist(**PAPER, T0=3e4, rho2=1.0)
    l = np.array([50.0, 200.0, 380.0])
    np.testing.assert_allclose(hs.natural_frequencies(four, l, 4, method="exact"),
                               hs.natural_frequencies(two, l, 4, method="exact"), rtol=1e-10)


def _case(system=None, guides=None):
    data = {"system": dict(PAPER, **(system or {})),
            "motion": dict(profile="stationary", l_start=200.0, duration=1.0)}
    if guides is not None:
        data["guides"] = guides
    return data


@pytest.mark.parametrize("system, guides, message", [
    (dict(T0=3e4, rho2=1.0), dict(T0=3e4), "`system.T0` and `guides.T0` are both given"),
    (dict(rho2=1.0), None, "`system.T0` is missing"),
    (dict(rho2=1.0), dict(count=3, T0=[1e4, 2e4]),
     "`guides.T0` has 2 values for `guides.count` = 3 ropes"),
    (dict(T0=3e4), dict(count=2, rho2=[1.0, -1.0]), "`guides.rho2[1]` = -1 kg/m must be positive"),
    (dict(T0=3e4, rho2=1.0), dict(count=0), "`guides.count` = 0 must lie in 1 .. 64"),
    (dict(T0=3e4, rho2=1.0), dict(count=2.5), "`guides.count` = 2.5 must be a whole number"),
    (dict(rho2=1.0), dict(T0=[3e4, 0.0]), "`guides.T0[1]` = 0 N must be positive: a guide rope "
     "without preload is slack"),
])
def test_bad_layouts_name_the_key(system, guides, message):
    with pytest.raises(hs.CaseFileError) as err:
        case_from_dict(_case(system, guides))
    assert message in str(err.value)


def test_a_four_rope_case_file_runs_from_the_cli(tmp_path):
    case = tmp_path / "four.toml"
    case.write_text("""
[system]
rho1 = 1.8
m1 = 530.0
L = 395.0
[guides]
count = 4
T0 = [1.4e4, 1.5e4, 1.5e4, 1.6e4]
rho2 = 0.5
[motion]
profile = "stationary"
l_start = 200.0
duration = 2.0
""")
    out = tmp_path / "f.csv"
    r = CliRunner().invoke(main, ["frequencies", str(case), "--lengths", "100:300:100",
                                  "--modes", "3", "--out", str(out)])
    assert r.exit_code == 0, r.output
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 0], [100.0, 200.0, 300.0])
    # the sums of this layout (ΣT0 = 6e4, Σρ2 = 2) are those of the paper's two ropes
    ref = hs.natural_frequencies(hs.Hoist(**PAPER, T0=3e4, rho2=1.0), table[:, 0], 3)
    np.testing.assert_allclose(table[:, 1:], ref, rtol=1e-8)  # the CSV has 10 digits
    bad = CliRunner().invoke(main, ["frequencies", str(case).replace("four", "none"), "--out",
                                    str(out)])
    assert bad.exit_code == 2
