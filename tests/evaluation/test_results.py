"""One owner of an evaluation's episodes and files (hauq_env.evaluation.results)."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from baselines import NominalModel, make_policy
from hauq_env.evaluation.disturbances import GUST_PROTOCOLS
from hauq_env.evaluation.metrics import METRIC_UNITS
from hauq_env.evaluation.protocol import evaluate_policy
from hauq_env.evaluation.results import episodes_csv_text, finite_mean, fly_episodes
from hauq_env.scenarios import make_scenario


@pytest.fixture(scope="module")
def pid():
    import gymnasium as gym

    return make_policy("pid", NominalModel.from_env(gym.make("HAUQTakeoff-v0",
                                                              scenario="randomized")))


def test_batches_do_not_change_the_episodes(pid):
    scenario = make_scenario("randomized")
    one = fly_episodes(pid, scenario, 5, 40, GUST_PROTOCOLS["standard"], batch_size=5)
    two = fly_episodes(pid, scenario, 5, 40, GUST_PROTOCOLS["standard"], batch_size=2)
    assert one.rows == two.rows and one.params == two.params
    assert [r["seed"] for r in one.rows] == [40.0, 41.0, 42.0, 43.0, 44.0]
    rows, base = evaluate_policy(pid, "randomized", 5, 40, GUST_PROTOCOLS["standard"])
    assert rows == one.rows and [b.scenario_params for b in base] == one.params


def test_the_base_run_alone_is_the_base_run_of_the_protocol(pid):
    scenario = make_scenario("randomized")
    full = fly_episodes(pid, scenario, 3, 7, None)
    base = fly_episodes(pid, scenario, 3, 7, None, quiet=False)
    assert all("disturbance_rejection_ratio" not in r for r in base.rows)
    assert [{k: v for k, v in r.items() if k != "disturbance_rejection_ratio"}
            for r in full.rows] == base.rows


def test_one_episode_table_with_optional_key_columns(pid):
    res = fly_episodes(pid, make_scenario("randomized"), 2, 3, GUST_PROTOCOLS["standard"])
    plain = list(csv.reader(io.StringIO(episodes_csv_text({"pid": res}))))
    keyed = list(csv.reader(io.StringIO(episodes_csv_text(
        {"pid": res}, {"pid": {"trial": "", "algo": "pid", "scenario": "randomized"}}))))
    assert plain[0][:3] == ["policy", "episode", "seed"]
    metrics = [m for m in METRIC_UNITS if m in res.rows[0]]
    assert plain[0][3:3 + len(metrics)] == metrics
    assert plain[0][3 + len(metrics):] == sorted(res.params[0])
    assert keyed[0] == ["policy", "trial", "algo", "scenario", *plain[0][1:]]
    for p, k in zip(plain[1:], keyed[1:], strict=True):
        assert k == [p[0], "", "pid", "randomized", *p[1:]]


def test_finite_mean_drops_nan_only():
    assert finite_mean([1.0, math.nan, 3.0]) == 2.0
    assert math.isnan(finite_mean([math.nan, math.nan]))
    assert math.isnan(finite_mean([]))
    assert finite_mean(np.array([math.inf, 1.0])) == math.inf
