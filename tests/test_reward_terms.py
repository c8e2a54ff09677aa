"""Optional effort terms of the reward (env.reward_*_weight): what each subtracts, known by hand from
the same step's physics, and nothing at all by default (the paper's reward)."""

import numpy as np
import pytest

from pathtrack.config import ConfigError
from pathtrack.envs import PathTrackingEnv


def paired_steps(weights, actions):
    plain = PathTrackingEnv(robot="ur5", control_mode="position")
    weighted = PathTrackingEnv(robot="ur5", control_mode="position", **weights)
    for env in (plain, weighted):
        env.reset(seed=0)
    out = []
    for action in actions:
        r0 = plain.step(action)[1]
        before = weighted.energy_abs
        r1 = weighted.step(action)[1]
        np.testing.assert_array_equal(weighted.joint_positions(), plain.joint_positions())  # the reward does not touch physics
        out.append((r0, r1, weighted.last_physics.torques.copy(), weighted.energy_abs - before))
    return out


def test_action_rate_term_is_the_squared_change_of_the_normalised_action():
    a1, a2 = np.array([0.5, -0.2, 0.1, 0.0, 0.3, -0.4]), np.array([-0.5, 0.2, 0.1, 0.0, 0.3, 0.6])
    (p1, w1, _, _), (p2, w2, _, _) = paired_steps({"reward_action_rate_weight": 0.3}, [a1, a2])
    assert p1 - w1 == pytest.approx(0.3 * np.sum(a1**2))  # from rest: the first change is from zero
    assert p2 - w2 == pytest.approx(0.3 * np.sum((a2 - a1) ** 2))


def test_torque_and_power_terms_are_the_steps_squared_torque_and_absolute_work():
    action = np.array([1.0, -1.0, 0.5, 0.2, -0.3, 0.1])
    ((p, w, torques, _),) = paired_steps({"reward_torque_weight": 1e-4}, [action])
    assert p - w == pytest.approx(1e-4 * np.sum(torques**2) * 0.002)
    ((p, w, _, work),) = paired_steps({"reward_power_weight": 0.05}, [action])
    assert work > 0 and p - w == pytest.approx(0.05 * work)


def test_the_default_reward_has_no_effort_terms_and_weights_are_non_negative():
    env = PathTrackingEnv(robot="ur5")
    assert not env._effort_terms
    with pytest.raises(ConfigError, match="reward_power_weight"):
        PathTrackingEnv(robot="ur5", reward_power_weight=-1.0)


def test_log_distance_reward_is_minus_log1p_of_the_distance_over_epsilon():
    from pathtrack.envs.rewards import log_distance

    assert log_distance(np.zeros(3), np.array([0.3, 0.4, 0.0])) == pytest.approx(-np.log(501.0))  # 0.5 m at 1 mm
    assert log_distance(np.ones(3), np.ones(3)) == 0.0
    # The same step under Eq. 15's -d and under log_distance: r_log = -ln(1 + d / eps) with d = -r_paper.
    plain = PathTrackingEnv(robot="ur5", control_mode="velocity")
    logged = PathTrackingEnv(robot="ur5", control_mode="velocity", reward="log_distance", reward_log_epsilon=0.002)
    for env in (plain, logged):
        env.reset(seed=0)
    for action in (np.full(6, 0.4), np.full(6, -0.2), np.zeros(6)):
        r_paper, r_log = plain.step(action)[1], logged.step(action)[1]
        assert r_paper < 0 and r_log == pytest.approx(-np.log1p(-r_paper / 0.002))
    with pytest.raises(ConfigError, match="reward_log_epsilon"):
        PathTrackingEnv(robot="ur5", reward="log_distance", reward_log_epsilon=0.0)


def test_log_linear_distance_reward_adds_a_linear_term_that_keeps_paying_far_from_the_path():
    from pathtrack.envs.rewards import log_distance, log_linear_distance

    far, farther = np.array([0.3, 0.4, 0.0]), np.array([0.6, 0.8, 0.0])  # 0.5 m and 1 m off
    assert log_linear_distance(np.zeros(3), far) == pytest.approx(-20 * 0.5 - np.log(501.0))
    assert log_linear_distance(np.zeros(3), far, epsilon=0.002, weight=4.0) == pytest.approx(-2.0 - np.log(251.0))
    assert log_linear_distance(np.ones(3), np.ones(3)) == 0.0
    # Coming back from 1 m to 0.5 m: the log term alone pays ln(1001/501) = 0.69, the linear term 10 more.
    gain_log = log_distance(np.zeros(3), far) - log_distance(np.zeros(3), farther)
    gain_blend = log_linear_distance(np.zeros(3), far) - log_linear_distance(np.zeros(3), farther)
    assert gain_log == pytest.approx(np.log(1001 / 501)) and gain_blend == pytest.approx(10 + gain_log)
    # The env passes epsilon and the weight on: the same steps as under -d, r = -w d - ln(1 + d / eps).
    plain = PathTrackingEnv(robot="ur5", control_mode="velocity")
    blended = PathTrackingEnv(robot="ur5", control_mode="velocity", reward="log_linear_distance",
                              reward_log_epsilon=0.002, reward_linear_weight=5.0)
    for env in (plain, blended):
        env.reset(seed=0)
    for action in (np.full(6, 0.4), np.full(6, -0.2), np.zeros(6)):
        r_paper, r_blend = plain.step(action)[1], blended.step(action)[1]
        assert r_paper < 0 and r_blend == pytest.approx(5.0 * r_paper - np.log1p(-r_paper / 0.002))
    with pytest.raises(ConfigError, match="reward_linear_weight"):
        PathTrackingEnv(robot="ur5", reward="log_linear_distance", reward_linear_weight=-1.0)
