"""The held-out benchmark suite: shipped, loadable, apart from the training seeds, trackable by Jacobian IK."""

from __future__ import annotations

import numpy as np
import pytest

from pathtrack.envs.observations import ANY_PATH_TERMS
from pathtrack.envs.sampled_path import SampledPathEnv
from pathtrack.paths.distributions import make_path_distribution
from pathtrack.paths.distributions.registry import PATH_DISTRIBUTIONS
from pathtrack.paths.heldout import (
    HELDOUT_ENTROPY,
    HELDOUT_WEIGHTS,
    SUITE_ENTROPY,
    SUITES,
    HeldoutSeedError,
    SuiteNotFoundError,
    heldout_seed_sequence,
    is_training_seed_sequence,
    load_suite,
)
from pathtrack.robots import Kinematics, build_model, get_robot


@pytest.mark.parametrize("version", SUITES)
@pytest.mark.parametrize("robot", ["ur5", "iiwa7"])
def test_suite_loads_with_at_least_30_paths_from_home_each_checked_by_ik(robot, version):
    suite = load_suite(robot, version)
    assert len(suite.paths) >= 30 and len(suite.records) == len(suite.paths)
    spec = get_robot(robot)
    home_ee = Kinematics(build_model(spec), spec).position(spec.home)
    for path, record in zip(suite.paths, suite.records):
        assert np.allclose(path.points[0], home_ee, atol=1e-6)
        assert record["name"] == path.name and record["n_points"] == path.n_points
        ik = record["jacobian_ik"]
        assert ik["mean_tracking_error"] <= suite.manifest["ik_check"]["max_mean_tracking_error_m"]
        assert ik["final_distance"] <= suite.manifest["ik_check"]["max_final_distance_m"]
    assert len({r["shape"] for r in suite.records}) >= 5
    assert suite.manifest["version"] == version and int(suite.manifest["entropy"]) == SUITE_ENTROPY[version]
    for record in suite.records:  # each path's stream is its suite's entropy and its (arm, index) key
        assert record["spawn_key"] == list(heldout_seed_sequence(robot, record["index"], SUITE_ENTROPY[version]).spawn_key)


@pytest.mark.parametrize("robot", ["ur5", "iiwa7"])
def test_suite_v2_is_v1s_paths_in_scenes_the_arm_can_follow_without_touching(robot):
    v1, v2 = load_suite(robot, "v1"), load_suite(robot, "v2")
    assert v2.manifest["ik_check"]["max_contact_steps"] == 0 and v2.manifest["arm_margin_m"] == 0.04
    assert all(r["jacobian_ik"]["contact_steps"] == 0 for r in v2.records)
    assert any(r["jacobian_ik"]["contact_steps"] > 0 for r in v1.records)  # what v2 is for
    first = {r["index"]: p for r, p in zip(v1.records, v1.paths)}
    shared = [(first[r["index"]], p) for r, p in zip(v2.records, v2.paths) if r["index"] in first]
    assert len(shared) >= 30  # the same seed streams draw the same end-point paths
    for old, new in shared:
        np.testing.assert_allclose(new.points, old.points, atol=1e-12)
        assert set(new.obstacles) <= set(old.obstacles)
    # v1 rejected some RRT draws because their obstacles pushed the baseline off; with the obstacles the links
    # would touch left out, v2 keeps them.
    added = [r for r in v2.records if r["index"] not in first]
    assert added and all(r["shape"] == "rrt" for r in added)


@pytest.mark.parametrize("robot", ["ur5", "iiwa7"])
def test_suite_v3_is_new_paths_under_v2s_rules(robot):
    v3 = load_suite(robot, "v3")
    assert SUITE_ENTROPY["v3"] not in (SUITE_ENTROPY["v1"], SUITE_ENTROPY["v2"]) and SUITE_ENTROPY["v3"] >= 2**64
    assert v3.manifest["ik_check"]["max_contact_steps"] == 0 and v3.manifest["arm_margin_m"] == 0.04
    assert all(r["jacobian_ik"]["contact_steps"] == 0 for r in v3.records)
    seen = {p.points.tobytes() for v in ("v1", "v2") for p in load_suite(robot, v).paths}
    assert not any(p.points.tobytes() in seen for p in v3.paths)  # not one path in common with the studied suites
    assert sum(r["shape"] == "rrt" for r in v3.records) >= 2


def test_heldout_seeds_are_outside_the_training_seed_space():
    suite = load_suite("ur5", "v1")
    for record in suite.records:
        sequence = np.random.SeedSequence(HELDOUT_ENTROPY, spawn_key=tuple(record["spawn_key"]))
        assert not is_training_seed_sequence(sequence)
    # A reset seed makes an empty-spawn-key sequence; no held-out stream equals any such one.
    heldout_state = heldout_seed_sequence("ur5", 0).generate_state(4)
    for seed in list(range(1000)) + [HELDOUT_ENTROPY]:
        assert is_training_seed_sequence(np.random.SeedSequence(seed))
        assert not np.array_equal(np.random.SeedSequence(seed).generate_state(4), heldout_state)
    with pytest.raises(HeldoutSeedError, match="below 2\\*\\*64"):
        heldout_seed_sequence("ur5", 0, entropy=12345)
    with pytest.raises(HeldoutSeedError):
        heldout_seed_sequence("ur5", -1)


def test_heldout_mix_differs_from_every_training_mix():
    for name in PATH_DISTRIBUTIONS:
        mix = {shape: weight for shape, (weight, _) in make_path_distribution(name).components.items()}
        keys = sorted(set(mix) | set(HELDOUT_WEIGHTS))
        share = lambda w: np.array([w.get(k, 0.0) for k in keys]) / sum(w.values())  # noqa: E731
        assert np.abs(share(HELDOUT_WEIGHTS) - share(mix)).max() > 0.05, name


def test_training_draws_never_reproduce_a_heldout_path():
    suite = {p.points.tobytes() for p in load_suite("ur5", "v1").paths}
    env = SampledPathEnv({"robot": "ur5", "observation_terms": ANY_PATH_TERMS, "terminate_at_goal": False},
                         path_source=make_path_distribution("any_path_v1"))
    for seed in range(30):
        env.reset(seed=seed)
        assert env.path.points.tobytes() not in suite


@pytest.mark.parametrize(("robot", "version", "named"), [("two_link", "v1", "two_link"), ("ur5", "v9", "'v9'")])
def test_a_suite_that_does_not_exist_is_refused_naming_what_does(robot, version, named):
    with pytest.raises(SuiteNotFoundError, match=named) as refusal:
        load_suite(robot, version)
    # Bad input (a ValueError, as the command line reports it), and still a missing file for older callers.
    assert isinstance(refusal.value, ValueError) and isinstance(refusal.value, FileNotFoundError)
    assert "ur5" in str(refusal.value) and "v1" in str(refusal.value)
