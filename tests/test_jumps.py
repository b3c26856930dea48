"""Tension jumps between samples (biped_hill.costs.jumps): found where they are, priced against a
brute-force integral along the jump, reported by the gait and refused by the strict rules."""

from types import SimpleNamespace

import numpy as np
import pytest

from biped_hill.costs import JUMP_TOL, tension_jumps
from biped_hill.gait import run_gait
from biped_hill.params import FeasibilityRules, HillParams, Sampling

HILL = HillParams(k1=2000.0, k2=5.0e4, c1=30.0, x_a0=0.2)


def _phase(t, tension, dtension, x_m, dx_m, hill=HILL, x_b0=0.1):
    """A one-muscle phase in the Hill law's inverse form (physical convention)."""
    x_a = x_m - x_b0 - tension / hill.k2
    dx_a = dx_m - dtension / hill.k2
    forces = SimpleNamespace(tension=tension[:, None], dtension=dtension[:, None])
    return SimpleNamespace(forces=forces, contractile=SimpleNamespace(x_a=x_a[:, None], dx_a=dx_a[:, None]))


def _smooth(t):
    """T (N), dT/dt, x_m (m), dx_m/dt of a smooth muscle."""
    return (
        800.0 + 300.0 * np.sin(9.0 * t),
        2700.0 * np.cos(9.0 * t),
        0.35 + 0.02 * np.sin(5.0 * t),
        0.1 * np.cos(5.0 * t),
    )


def _brute_force(t_jump, size, hill=HILL, x_b0=0.1, n=200_001):
    """int |F_h| |dx_a| and int F_h (-dx_a) along the jump at fixed x_m, without the damper, on a
    fine path of the exact state at t_jump."""
    tension, _, x_m, _ = _smooth(np.array([t_jump]))
    path = tension[0] + np.linspace(0.0, size, n)
    x_a = x_m[0] - x_b0 - path / hill.k2
    f_h = path - hill.k1 * (x_a - hill.x_a0)
    dx_a = np.diff(x_a)
    mid = 0.5 * (f_h[1:] + f_h[:-1])
    return float(np.sum(np.abs(mid) * np.abs(dx_a))), float(np.sum(-mid * dx_a))


@pytest.mark.parametrize("size", [450.0, -450.0, -1500.0])
def test_a_jump_is_found_and_priced_as_the_brute_force_integral(size):
    t = np.linspace(0.0, 0.2, 201)
    k = 120
    t_jump = 0.5 * (t[k] + t[k + 1])  # the middle of interval k, where the estimate places it
    tension, dtension, x_m, dx_m = _smooth(t)
    tension = tension + np.where(t > t_jump, size, 0.0)
    phase = _phase(t, tension, dtension, x_m, dx_m)
    j = tension_jumps((phase, phase), (t, t), HILL)  # the same phase twice: two jumps
    assert j.count[0] == 2 and j.size[0] == pytest.approx(size, rel=1e-6), "the jump's size"
    assert j.time[0] == t_jump, "the jump's time: the middle of its interval"
    work, stored = _brute_force(t_jump, size)
    # the state before the jump is extrapolated to the interval's middle by its rates: O(h^2)
    assert j.work[0] == pytest.approx(2 * work, rel=1e-4), "absolute work without the damper vs brute force"
    assert j.stored[0] == pytest.approx(2 * stored, rel=1e-4), "stored energy vs brute force"
    assert j.impulse[0] == pytest.approx(HILL.c1 * abs(size) / HILL.k2, rel=1e-6), "c1 |dT| / k2"


def test_smooth_tensions_and_kinks_are_no_jumps():
    t = np.linspace(0.0, 0.2, 201)
    tension, dtension, x_m, dx_m = _smooth(t)
    smooth = _phase(t, tension, dtension, x_m, dx_m)
    # a kink inside interval 195: T continuous, its rate switching by 2e6 N/s leaves an
    # unexplained change 0.2 h 2e6 = 400 N, above 1 % of the peak but within the kink's bound
    t_kink = 0.3 * t[195] + 0.7 * t[196]
    kinked = tension + 2.0e6 * np.maximum(t - t_kink, 0.0)
    rate = dtension + np.where(t > t_kink, 2.0e6, 0.0)
    kink = _phase(t, kinked, rate, x_m, dx_m)
    assert 400.0 > JUMP_TOL * np.max(kinked)
    for phase, what in ((smooth, "smooth"), (kink, "kink")):
        j = tension_jumps((phase, phase), (t, t), HILL)
        assert j.count[0] == 0 and j.size[0] == 0.0 and np.isnan(j.time[0]), what
    # beside the kink, a jump of three times the tolerance is found
    small = 3.0 * JUMP_TOL * np.max(np.abs(kinked))
    jumped = _phase(t, kinked + np.where(t > t[100], small, 0.0), rate, x_m, dx_m)
    j = tension_jumps((jumped, jumped), (t, t), HILL)
    assert j.count[0] == 2 and j.size[0] == pytest.approx(small, rel=1e-6)


def test_biarticular_min_work_jumps_where_the_issue_says_and_the_default_does_not():
    jumps = {}
    for samples in (400, 1600):
        s = run_gait(arrangement="biarticular", sharing="min-work", sampling=Sampling(samples=samples)).summary
        labels = s.arrangement
        i = 6  # hip_2_extensor
        assert s.tension_jump[i] == pytest.approx(-629.0, abs=1.5), f"{labels}: hip_2_extensor's jump, {samples}"
        assert s.tension_jump_time[i] == pytest.approx(0.268, abs=1e-3), f"its time, {samples} samples"
        jumps[samples] = s
    coarse, fine = jumps[400], jumps[1600]
    # a jump, not a sampling artefact: the same size and work at four times the samples
    assert np.allclose(coarse.tension_jump, fine.tension_jump, atol=1.5)
    assert sum(coarse.tension_jump_work) == pytest.approx(sum(fine.tension_jump_work), rel=1e-2)
    assert 0.03 < sum(coarse.tension_jump_work) / coarse.work_fh < 0.04, "about 31 J of 889 J: 3.5 % of W_Fh"
    for kw in (dict(), dict(arrangement="biarticular"), dict(arrangement="antagonist")):
        s = run_gait(**kw).summary
        assert not any(s.tension_jump) and not any(s.tension_jump_work), f"{kw}: no jumps"


def test_the_strict_rules_refuse_a_jump_and_the_papers_do_not():
    r = run_gait(arrangement="biarticular", sharing="min-work", hill=HillParams(x_a0=0.05))
    assert not any("tension jumps" in why for why in r.summary.infeasible_reasons)
    assert r.verdict.jump_size[6] == r.summary.tension_jump[6] and not r.verdict.jump.any()
    strict = run_gait(
        arrangement="biarticular", sharing="min-work", hill=HillParams(x_a0=0.05), rules=FeasibilityRules(strict=True)
    )
    why = [w for w in strict.summary.infeasible_reasons if "tension jumps" in w]
    assert len(why) == 3 and why[0].startswith("muscle hip_2_extensor: tension jumps -629.2 N between samples")
    assert "impulsive contractile force" in why[0] and "COT_Fh does not count" in why[0]
    assert strict.summary.cot_fh == r.summary.cot_fh, "the jumps are reported, not counted"


def test_the_paper_convention_reports_the_tension_jump():
    physical = run_gait(arrangement="biarticular", sharing="min-work").summary
    paper = run_gait(arrangement="biarticular", sharing="min-work", hill=HillParams(convention="paper")).summary
    assert paper.tension_jump == physical.tension_jump
    np.testing.assert_array_equal(paper.tension_jump_time, physical.tension_jump_time)
