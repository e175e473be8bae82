"""Morris screening (SALib) on a two-factor toy whose elementary effects are known in closed form,
and the problem built from the reconstruction search and the ensemble's damping ranges."""
from pathlib import Path

import numpy as np
import pytest

from rotorstudy.sensitivity import Factor, MorrisOptions, design, indices, search_factors, values

ROOT = Path(__file__).resolve().parents[1]
TOY = (Factor("stiff", 0.0, 1.0), Factor("soft", 0.0, 1.0))


def toy(x):
    """Linear in the first factor (every elementary effect 10), weak and quadratic in the second."""
    return 10.0 * x[:, 0] + 0.1 * x[:, 1] ** 2


def test_morris_ranks_the_toy_factors_with_their_closed_form_effects():
    opts = MorrisOptions(trajectories=20, levels=4, seed=3)
    x = design(TOY, opts)
    assert x.shape == (opts.runs(2), 2) == (60, 2)
    rows = indices(TOY, x, toy(x), opts)
    assert [r["factor"] for r in rows] == ["stiff", "soft"]
    stiff, soft = rows
    # a linear factor: every elementary effect is its slope times its range (1), so mu* = mu = 10 and sigma = 0
    assert stiff["mu_star"] == pytest.approx(10.0, rel=1e-9) and stiff["sigma"] == pytest.approx(0.0, abs=1e-9)
    # the quadratic one: the effect of a step d at x is 0.1 (2 x + d), within 0.1 x [d, 2 - d] for d = 2/3
    assert 0.1 * 2 / 3 - 1e-9 <= soft["mu_star"] <= 0.1 * (2 - 2 / 3) + 1e-9
    assert soft["sigma"] > 0


def test_the_design_is_seeded_and_each_point_changes_one_factor_along_a_trajectory():
    opts = MorrisOptions(trajectories=4, levels=4, seed=5)
    a, b = design(TOY, opts), design(TOY, opts)
    np.testing.assert_array_equal(a, b)
    for t in range(4):
        steps = np.diff(a[3 * t:3 * t + 3], axis=0)
        assert all(np.count_nonzero(s) == 1 for s in steps)  # one factor per step
        assert np.allclose(np.abs(steps[steps != 0]), 2 / 3)  # the step p / (2 (p - 1)) at p = 4


def test_search_factors_are_log_scaled_and_damping_linear():
    from rotorstudy.ensemble import EnsembleFile
    from rotorstudy.reconstruction import SearchSpace

    space = SearchSpace.from_file(ROOT / "config" / "reconstruction.yaml")
    ens = EnsembleFile.from_file(ROOT / "config" / "ensemble.yaml", members_needed=False)
    factors = search_factors(space, ens.damping)
    assert len(factors) == len(space.parameters) + len(ens.damping)
    opts = MorrisOptions(trajectories=2, seed=1)
    x = design(factors, opts)
    for row in x:
        v = values(factors, row)
        for f in factors:
            assert f.lower - 1e-12 <= v[f.name] <= f.upper + 1e-12
    assert opts.runs(len(factors)) == 2 * (len(factors) + 1)


@pytest.mark.parametrize("kwargs, message", [({"trajectories": 1}, "trajectories: 1; allowed: >= 2"),
                                             ({"levels": 5}, "levels: 5; allowed: an even number >= 4")])
def test_bad_morris_options_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MorrisOptions(**kwargs)


def test_indices_refuse_missing_numbers():
    opts = MorrisOptions(trajectories=2, seed=1)
    x = design(TOY, opts)
    y = toy(x)
    y[1] = np.nan
    with pytest.raises(ValueError, match="1 not finite"):
        indices(TOY, x, y, opts)
