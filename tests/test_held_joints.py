"""env.held_joints: joints the policy does not move (their action entries ignored), and how to find the joints that
cannot move the end point."""

from __future__ import annotations

import numpy as np
import pytest

from pathtrack.config import ConfigError, EnvConfig
from pathtrack.envs import PathTrackingEnv
from pathtrack.envs.observations import ANY_PATH_TERMS


@pytest.mark.parametrize(("robot", "null"), [("ur5", (5,)), ("iiwa7", (6,)), ("two_link", ())])
def test_the_last_joint_of_each_3d_arm_cannot_move_the_end_point(robot, null):
    env = PathTrackingEnv({"robot": robot, "control_mode": "position" if robot == "two_link" else "velocity"})
    assert env.kinematics.end_point_null_joints() == null
    # By hand: turning that joint alone leaves the end point where it is; turning any other one moves it.
    q = env.kinematics.spec.home.copy()
    for j in range(env.robot.dof):
        turned = q.copy()
        turned[j] += 0.7
        moved = np.linalg.norm(env.kinematics.position(turned) - env.kinematics.position(q))
        assert (moved < 1e-9) == (j in null), f"joint {j}: the end point moved {moved} m"


@pytest.mark.parametrize("control_mode", ["velocity", "position"])
def test_a_held_joint_ignores_its_action_and_the_others_move(control_mode):
    config = {"robot": "ur5", "control_mode": control_mode, "observation_terms": ANY_PATH_TERMS, "held_joints": (5,)}
    held, free = PathTrackingEnv(config), PathTrackingEnv({**config, "held_joints": ()})
    held.reset(seed=0)
    free.reset(seed=0)
    q0 = held.joint_positions().copy()
    rng = np.random.default_rng(1)
    for _ in range(20):
        action = rng.uniform(-1, 1, 6)
        obs, *_ = held.step(action)
        free.step(action)
    assert held.last_action[5] == 0.0 and held.last_action[:5] == pytest.approx(np.clip(action[:5], -1, 1))
    assert abs(held.joint_positions()[5] - q0[5]) < 1e-3  # held (the PID's small error only)
    assert abs(free.joint_positions()[5] - q0[5]) > 0.05  # the same actions turn it when it is not held
    assert np.abs(held.joint_positions()[:5] - q0[:5]).max() > 0.05
    # The end point does not care: wrist 3 cannot move it, so both arms' end points agree closely.
    assert np.linalg.norm(held.end_point() - free.end_point()) < 0.02


def test_held_joints_bad_input_names_the_field_and_what_is_allowed():
    with pytest.raises(ValueError, match="held_joints must be distinct joint indices >= 0"):
        EnvConfig(robot="ur5", held_joints=(-1,))
    with pytest.raises(ValueError, match="held_joints must be distinct"):
        EnvConfig(robot="ur5", held_joints=(5, 5))
    with pytest.raises(ConfigError, match=r"held_joints \[6\]: robot 'ur5' has joints 0..5"):
        PathTrackingEnv({"robot": "ur5", "held_joints": (6,)})
    with pytest.raises(ConfigError, match="at least one must stay free"):
        PathTrackingEnv({"robot": "two_link", "control_mode": "position", "held_joints": (0, 1)})


def test_the_deployment_contract_names_the_held_joints():
    from pathtrack.config import load_run_config
    from pathtrack.deploy.contract import build_contract, contract_markdown

    held = load_run_config("ur5_any_path_sincos", ["env.held_joints=[5]"])
    contract = build_contract(held, PathTrackingEnv(held.env))
    assert contract["action"]["held_joints"] == [5]
    assert "**held joints** [5]" in contract_markdown(contract, "actor.npz")
    free = load_run_config("ur5_any_path_sincos")
    assert "held_joints" not in build_contract(free, PathTrackingEnv(free.env))["action"]  # unchanged contracts
