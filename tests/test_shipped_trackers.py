"""The shipped general trackers: loadable without torch, used by `pathtrack track` by default, results reproducible."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pathtrack.cli import main
from pathtrack.envs.sampled_path import benchmark_env
from pathtrack.evaluation.benchmark import track_paths
from pathtrack.paths import DesiredPath
from pathtrack.paths.heldout import load_suite
from pathtrack.pretrained import ActorTracker, load_tracker, shipped_trackers


@pytest.mark.parametrize("robot", ["ur5", "iiwa7"])
def test_general_tracker_is_shipped_with_its_config_and_benchmark(robot):
    assert f"{robot}_any_path" in shipped_trackers()
    tracker = load_tracker(f"{robot}_any_path")
    assert tracker.env_config.robot == robot and tracker.env_config.path.sampler == "any_path_v1"
    env = benchmark_env(tracker.env_config)
    assert tracker.actor.obs_dim == env.observation_space.shape[0]
    shipped = tracker.shipped_benchmark
    assert shipped["suite"] == "v1" and shipped["summary"]["policy"]["paths"] == len(load_suite(robot).paths)


def test_the_log_reward_tracker_is_shipped_with_the_config_it_was_trained_with():
    tracker = load_tracker("ur5_any_path_log")
    assert tracker.env_config.reward == "log_distance" and tracker.env_config.path.sampler == "any_path_v1"
    assert tracker.actor.obs_dim == benchmark_env(tracker.env_config).observation_space.shape[0]


def test_the_session_18_ur5_tracker_is_the_sincos_config_trained_two_hours_at_half_an_update_per_transition():
    tracker = load_tracker("ur5_any_path_sincos_utd05")
    config = tracker.env_config
    assert config.observation_terms[0] == "joint_pos_sincos" and config.reward == "log_distance"
    training = tracker.shipped_benchmark["training"]
    first = training["continued_from"]
    assert training["gradient_steps"] == 4 and training["num_envs"] == 8  # UTD 0.5
    assert training["distribution"] == first["distribution"] == "any_path_v6" and first["continued_from"] is None
    assert training["total_wall_time_s"] == pytest.approx(training["wall_time_s"] + first["wall_time_s"])
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]


def test_the_60_minute_ur5_tracker_was_trained_in_one_leg_at_a_quarter_update_per_transition():
    tracker = load_tracker("ur5_any_path_sincos_utd025")
    training = tracker.shipped_benchmark["training"]
    assert training["continued_from"] is None and training["gradient_steps"] == 2 and training["num_envs"] == 8
    assert training["distribution"] == tracker.env_config.path.sampler == "any_path_v6"
    assert training["total_wall_time_s"] == training["wall_time_s"] <= 60.5 * 60  # the 60-minute aim
    assert tracker.actor.obs_dim == benchmark_env(tracker.env_config).observation_space.shape[0]


@pytest.mark.parametrize("name, distribution", [
    ("ur5_any_path_sincos_60min", "any_path_v8"),  # with paths past the base axis
    ("ur5_any_path_sincos_touch_60min", "any_path_v9"),  # v8 + scenes a link touches lightly
    ("ur5_any_path_sincos_position_60min", "any_path_v9"),  # the same, in position mode
])
def test_the_60_minute_ur5_trackers_on_v8_and_v9_were_trained_in_one_leg(name, distribution):
    tracker = load_tracker(name)
    config = tracker.env_config
    assert config.observation_terms[0] == "joint_pos_sincos" and config.reward == "log_distance"
    training = tracker.shipped_benchmark["training"]
    assert training["continued_from"] is None and training["gradient_steps"] == 2 and training["num_envs"] == 8
    assert training["distribution"] == config.path.sampler == distribution  # from scratch, no earlier leg
    assert training["total_wall_time_s"] == training["wall_time_s"] <= 60.5 * 60  # the 60-minute aim
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]


def test_the_position_mode_ur5_tracker_commands_position_increments_and_observes_the_set_point_lead():
    tracker = load_tracker("ur5_any_path_sincos_position_60min")
    config = tracker.env_config
    assert config.control_mode == "position" and config.resolved_max_increment == 0.1
    assert "joint_pos_ref_delta" in config.observation_terms and "joint_vel_ref" not in config.observation_terms


def test_the_end_effector_frame_ur5_tracker_sees_the_path_from_the_tool_and_was_trained_like_the_touch_one():
    tracker, touch = load_tracker("ur5_any_path_sincos_ee_frame"), load_tracker("ur5_any_path_sincos_touch_60min")
    config = tracker.env_config
    assert config.observation_terms == ("joint_pos_sincos", "joint_vel", "joint_vel_ref", "target_delta_ee",
                                        "path_velocity_ee", "prev_action")
    assert config.model_copy(update={"observation_terms": touch.env_config.observation_terms}) == touch.env_config
    training = tracker.shipped_benchmark["training"]
    assert training["continued_from"] is None and training["distribution"] == config.path.sampler == "any_path_v9"
    assert training["steps"] == 872936  # the touch tracker's count: an ablation at equal steps, shipped by its rule
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0] == 36


def test_the_long_path_ur5_tracker_continued_the_60_minute_one_on_long_rrt_paths():
    tracker = load_tracker("ur5_any_path_sincos_long")
    training = tracker.shipped_benchmark["training"]
    first = training["continued_from"]
    assert first["run"].endswith("ur5_ap_sincos_v6_utd025_s18") and first["distribution"] == "any_path_v6"
    assert training["distribution"] == tracker.env_config.path.sampler == "any_path_v7"  # v6 + long RRT paths
    assert training["gradient_steps"] == 2 and training["num_envs"] == 8  # UTD 0.25 in both legs
    assert training["total_wall_time_s"] == pytest.approx(training["wall_time_s"] + first["wall_time_s"])
    assert tracker.actor.obs_dim == benchmark_env(tracker.env_config).observation_space.shape[0]

def test_the_default_ur5_tracker_continued_the_long_path_one_on_paths_past_the_base_axis():
    from pathtrack.pretrained import default_tracker_name

    assert default_tracker_name("ur5") == "ur5_any_path_sincos_near_axis" and default_tracker_name("iiwa7") == "iiwa7_any_path_sincos"
    tracker = load_tracker("ur5_any_path_sincos_near_axis")
    config = tracker.env_config
    assert config.observation_terms[0] == "joint_pos_sincos" and config.reward == "log_distance"
    training = tracker.shipped_benchmark["training"]
    legs = [training, training["continued_from"], training["continued_from"]["continued_from"]]
    assert [leg["distribution"] for leg in legs] == ["any_path_v8", "any_path_v7", "any_path_v6"]
    assert legs[1]["run"].endswith("ur5_ap_sincos_v7_utd025_ft_s19") and legs[2]["continued_from"] is None
    assert config.path.sampler == "any_path_v8" and training["gradient_steps"] == 2 and training["num_envs"] == 8
    assert training["total_wall_time_s"] == pytest.approx(sum(leg["wall_time_s"] for leg in legs))
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]


def test_the_default_iiwa_tracker_observes_sines_and_cosines_and_was_trained_in_one_60_minute_leg():
    tracker = load_tracker("iiwa7_any_path_sincos")
    config = tracker.env_config
    assert config.robot == "iiwa7" and config.observation_terms[0] == "joint_pos_sincos" and config.reward == "log_distance"
    training = tracker.shipped_benchmark["training"]
    assert training["continued_from"] is None and training["gradient_steps"] == 2 and training["num_envs"] == 8
    assert training["distribution"] == config.path.sampler == "any_path_v6"
    assert training["total_wall_time_s"] == training["wall_time_s"] <= 60.5 * 60
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]
    # The shipped numbers are what it does on the first held-out paths (as for the UR5 trackers below).
    suite = load_suite("iiwa7", tracker.shipped_benchmark["suite"])
    again = track_paths(benchmark_env(config), {"policy": ActorTracker(tracker.actor)}, suite.paths[:2])["policy"]
    for row, shipped in zip(again, tracker.shipped_benchmark["per_path"]["policy"][:2]):
        assert row["path"] == shipped["path"]
        assert row["mean_tracking_error"] == pytest.approx(shipped["mean_tracking_error"], rel=1e-4)


def test_the_position_mode_iiwa_tracker_was_trained_like_the_iiwa_default_and_reproduces_its_shipped_numbers():
    tracker = load_tracker("iiwa7_any_path_sincos_position_60min")
    config = tracker.env_config
    assert config.robot == "iiwa7" and config.control_mode == "position" and config.resolved_max_increment == 0.1
    assert "joint_pos_ref_delta" in config.observation_terms and "joint_vel_ref" not in config.observation_terms
    training = tracker.shipped_benchmark["training"]
    assert training["continued_from"] is None and training["gradient_steps"] == 2 and training["num_envs"] == 8
    assert training["distribution"] == config.path.sampler == "any_path_v6"  # the iiwa default's distribution
    assert training["total_wall_time_s"] == training["wall_time_s"] <= 60.5 * 60
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]
    suite = load_suite("iiwa7", tracker.shipped_benchmark["suite"])
    env = benchmark_env(config)
    assert env.config.control_mode == "position"  # the Jacobian IK beside it runs in position mode too
    again = track_paths(env, {"policy": ActorTracker(tracker.actor)}, suite.paths[:2])["policy"]
    for row, shipped in zip(again, tracker.shipped_benchmark["per_path"]["policy"][:2]):
        assert row["path"] == shipped["path"]
        assert row["mean_tracking_error"] == pytest.approx(shipped["mean_tracking_error"], rel=1e-4)
        assert row["final_distance"] == pytest.approx(shipped["final_distance"], rel=1e-4)


def test_the_session_16_ur5_tracker_observes_sines_and_cosines_and_was_trained_in_two_legs():
    tracker = load_tracker("ur5_any_path_sincos")
    config = tracker.env_config
    assert config.observation_terms[0] == "joint_pos_sincos" and config.reward == "log_distance"
    assert config.path.sampler == "any_path_v6"  # the distribution of its last leg, the saved config's
    training = tracker.shipped_benchmark["training"]
    assert training["distribution"] == "any_path_v6" and training["continued_from"]["distribution"] == "any_path_v1"
    assert training["total_wall_time_s"] == pytest.approx(
        training["wall_time_s"] + training["continued_from"]["wall_time_s"])
    assert tracker.actor.obs_dim == benchmark_env(config).observation_space.shape[0]


@pytest.mark.parametrize("name", ["ur5_any_path", "ur5_any_path_log", "ur5_any_path_sincos", "ur5_any_path_sincos_utd05",
                                  "ur5_any_path_sincos_utd025", "ur5_any_path_sincos_long",
                                  "ur5_any_path_sincos_near_axis", "ur5_any_path_sincos_60min",
                                  "ur5_any_path_sincos_touch_60min", "ur5_any_path_sincos_position_60min",
                                  "ur5_any_path_sincos_ee_frame"])
def test_shipped_benchmark_numbers_are_what_the_tracker_does(name):
    tracker = load_tracker(name)
    suite = load_suite("ur5", tracker.shipped_benchmark["suite"])
    env = benchmark_env(tracker.env_config)
    again = track_paths(env, {"policy": ActorTracker(tracker.actor)}, suite.paths[:2])["policy"]
    for row, shipped in zip(again, tracker.shipped_benchmark["per_path"]["policy"][:2]):
        assert row["path"] == shipped["path"]
        # Not bit for bit: the actor's float32 products round differently on another CPU (1.6e-6 relative on
        # an AMD EPYC against the Xeon that benchmarked it); other weights or physics would move them by far more.
        assert row["mean_tracking_error"] == pytest.approx(shipped["mean_tracking_error"], rel=1e-4)
        assert row["final_distance"] == pytest.approx(shipped["final_distance"], rel=1e-4)


def test_track_uses_the_shipped_tracker_by_default(tmp_path, capsys):
    env = benchmark_env(load_tracker("ur5_any_path").env_config)
    env.reset(seed=0)
    start = env.end_point()
    line = DesiredPath.one_point_per_step(start + np.outer(np.linspace(0, 0.1, 30), [0.0, 0.0, -1.0]), name="down")
    line.save(tmp_path / "down.csv")
    assert main(["track", "--robot", "ur5", "--path", str(tmp_path / "down.csv"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"policy", "jacobian_ik"}
    assert out["policy"]["mean_tracking_error"] < 0.1  # a trained tracker, not a random actor
