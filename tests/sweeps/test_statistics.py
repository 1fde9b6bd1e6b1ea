"""The sweep's statistics are rliable's: the fast forms of its IQM and probability of
improvement give its values, and the bootstrap intervals are its own."""

from __future__ import annotations

import numpy as np
import pytest
from rliable import library, metrics

from sweeps.statistics import (
    _seeded,
    _three,
    aggregate,
    improvement,
    improvement_probability,
    iqm,
)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 20, 100, 101])
def test_iqm_median_mean_equal_rliable_and_numpy(n):
    scores = np.random.default_rng(n).normal(size=(n, 1))
    assert iqm(scores) == metrics.aggregate_iqm(scores)
    # (one sort for all three: the IQM's sum may take its terms in another order)
    np.testing.assert_allclose(
        _three(scores), [metrics.aggregate_iqm(scores), np.median(scores), np.mean(scores)],
        rtol=1e-14, atol=1e-17)


@pytest.mark.parametrize("shape", [(5, 1), (1, 1), (5, 10), (3, 4)])
def test_probability_of_improvement_equals_rliable(shape):
    rng = np.random.default_rng(sum(shape))
    for x, y in [
        (rng.normal(size=shape), rng.normal(size=(4, shape[1]))),
        (rng.integers(0, 3, size=shape) / 2, rng.integers(0, 3, size=(4, shape[1])) / 2),
        (np.full(shape, 0.5), np.full(shape, 0.5)),  # rliable's equal-arrays case
        (np.ones(shape), np.zeros((1, shape[1]))),  # a controller: one run
    ]:
        assert improvement_probability(x, y) == pytest.approx(
            metrics.probability_of_improvement(x, y), abs=1e-12)


def test_intervals_are_rliables_bootstrap():
    values = np.random.default_rng(3).random(5)
    ours = aggregate(values, "runs", reps=500, seed=7)
    with _seeded(7):
        point, ci = library.get_interval_estimates(
            {"x": values[:, None]}, lambda s: np.array(
                [metrics.aggregate_iqm(s), np.median(s), np.mean(s)]),
            reps=500, random_state=np.random.RandomState(7))
    assert ours["iqm"] == pytest.approx(point["x"][0], abs=1e-12)
    assert ours["iqm_ci"] == pytest.approx(list(ci["x"][:, 0]), abs=1e-12)
    assert ours["median_ci"] == pytest.approx(list(ci["x"][:, 1]), abs=1e-12)
    x, y = values[:, None], values[::-1, None] + 0.05
    ours = improvement(x, y, "success", reps=500, seed=7)
    with _seeded(7):
        _, ci = library.get_interval_estimates(
            {"xy": [x, y]}, metrics.probability_of_improvement, reps=500,
            random_state=np.random.RandomState(7))
    assert ours["ci"] == pytest.approx(list(np.ravel(ci["xy"])), abs=1e-12)
    assert ours["p"] == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)


def test_an_interval_is_reproducible_and_leaves_numpys_generator_alone():
    values = np.random.default_rng(4).random(6)
    np.random.seed(123)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a = aggregate(values, "runs", reps=300, seed=1)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002
    assert aggregate(values, "runs", reps=300, seed=1) == a


def test_a_scenario_enters_only_where_both_sides_have_a_value():
    rng = np.random.default_rng(5)
    x, y = rng.random((5, 4)), rng.random((1, 4))
    x[:, 2] = np.nan  # e.g. every gust run of this scenario crashed: no deviation
    r = improvement(x, y, "success", reps=200)
    assert r["tasks"] == 3
    keep = [0, 1, 3]
    assert r["p"] == pytest.approx(metrics.probability_of_improvement(x[:, keep], y[:, keep]))
    x[0, 0] = np.nan  # one run without a value on an entering scenario: that run is left out
    r = improvement(x, y, "success", reps=200)
    assert r["tasks"] == 3 and r["p"] == pytest.approx(
        metrics.probability_of_improvement(x[1:, keep], y[:, keep]))
    assert improvement(np.full((2, 1), np.nan), y[:, :1], "success")["tasks"] == 0


def test_a_controllers_table_cell_is_its_mean_over_episodes_a_learned_groups_its_iqm():
    """95 take-offs of 100: the episodes' IQM is 1, the success rate 0.95. A controller
    is one run whose score is that rate; a learned group's cell is the IQM of its runs."""
    from sweeps.tables import group_cell

    episodes = aggregate(np.array([1.0] * 95 + [0.0] * 5), "episodes", reps=200)
    assert episodes["iqm"] == 1.0 and episodes["mean"] == pytest.approx(0.95)
    controller = {"kind": "controller", "runs_per_scenario": {"s": 1},
                  "scenarios": {"s": {"success": episodes}}}
    lo, hi = episodes["mean_ci"]
    assert str(group_cell(controller, "s", "success")) == f"0.95 [{lo:.3g}, {hi:.3g}]"
    assert lo < 0.95 < hi
    runs = aggregate(np.array([0.0, 0.2, 0.9, 1.0, 1.0]), "runs", reps=200)
    learned = {"kind": "learned", "runs_per_scenario": {"s": 5},
               "scenarios": {"s": {"success": runs}}}
    assert str(group_cell(learned, "s", "success")).startswith(f"{runs['iqm']:.3g} [")
    assert runs["iqm"] != pytest.approx(runs["mean"])


def test_two_controllers_are_compared_over_their_episodes():
    """A controller is one run: against a learned group it enters as its test mean, but two
    controllers are compared episode against episode (with an interval over episodes),
    and over several scenarios by the mean of those probabilities."""
    from sweeps.report import pair_improvement

    rng = np.random.default_rng(3)
    gust = "gust_peak_deviation_m"  # smaller is better
    a = {"s1": rng.normal(0.08, 0.01, 50), "s2": rng.normal(0.10, 0.01, 50)}
    b = {"s1": rng.normal(0.10, 0.01, 50), "s2": rng.normal(0.10, 0.01, 50)}
    b["s2"][:10] = np.nan  # episodes without a value (crashed before the gust)
    per_episode = {(g, s, gust): v[s] for g, v in (("a", a), ("b", b)) for s in a}
    per_run = {(g, s, gust): {g: float(np.nanmean(v[s]))} for g, v in (("a", a), ("b", b))
               for s in a}
    per_run.update({("ppo", s, gust): {f"ppo-s{i}": 0.09 + 0.01 * i for i in range(3)}
                    for s in a})
    controllers = {"a", "b"}
    one = pair_improvement(per_run, per_episode, controllers, "a", "b", ["s1"], gust, 200, 0)
    expected = improvement_probability(-a["s1"][:, None], -b["s1"][:, None])
    assert one["interval"] == "episodes" and one["p"] == pytest.approx(expected)
    assert one["ci"][0] <= one["p"] <= one["ci"][1] and one["p"] > 0.8
    s2 = improvement_probability(-a["s2"][:, None], -b["s2"][10:, None])
    both = pair_improvement(per_run, per_episode, controllers, "a", "b", ["s1", "s2"], gust,
                            200, 0)
    assert both["interval"] == "none" and both["tasks"] == 2
    assert both["p"] == pytest.approx((expected + s2) / 2)
    # against a learned group, a controller is one run: its test mean
    learned = pair_improvement(per_run, per_episode, controllers, "ppo", "a", ["s1"], gust,
                               200, 0)
    assert learned["interval"] == "runs"
    assert learned["p"] == pytest.approx(improvement_probability(
        -np.array([[0.09], [0.10], [0.11]]), -np.array([[np.nanmean(a["s1"])]])))
