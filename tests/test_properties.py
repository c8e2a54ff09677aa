"""Property-based tests: random valid actions, seeds and configurations keep the MDP finite and in its spaces;
random invalid configurations are refused with a message naming the field."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pathtrack.config import ConfigError, EnvConfig, validate
from pathtrack.envs import PathTrackingEnv

_ENVS: dict = {}


def env_for(robot: str, mode: str, interval: int, noise: bool, terminal: bool) -> PathTrackingEnv:
    key = (robot, mode, interval, noise, terminal)
    if key not in _ENVS:
        _ENVS[key] = PathTrackingEnv(
            robot=robot, control_mode=mode, interval=interval, observation_noise=noise, terminal_reward=terminal
        )
    return _ENVS[key]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    robot=st.sampled_from(["two_link", "ur5", "iiwa7"]),
    mode=st.sampled_from(["position", "velocity"]),
    interval=st.sampled_from([1, 5, 10]),
    noise=st.booleans(),
    terminal=st.booleans(),
    seed=st.integers(0, 2**31 - 1),
    data=st.data(),
)
def test_random_valid_actions_keep_everything_finite_and_in_space(robot, mode, interval, noise, terminal, seed, data):
    env = env_for(robot, mode, interval, noise, terminal)
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    actions = data.draw(
        st.lists(
            st.lists(st.floats(-1.0, 1.0, width=32), min_size=env.robot.dof, max_size=env.robot.dof),
            min_size=1,
            max_size=30,
        )
    )
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array(a, dtype=np.float32))
        assert env.observation_space.contains(obs) and np.all(np.isfinite(obs))
        assert np.isfinite(reward)
        assert np.all(np.abs(info["torque"]) <= env.robot.torque_limit + 1e-9)
        assert not info["diverged"]
        if terminated or truncated:
            break


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), big=st.floats(1.0, 1e6), sign=st.sampled_from([-1.0, 1.0]))
def test_over_range_actions_are_clipped_not_amplified(seed, big, sign):
    env = env_for("ur5", "position", 1, False, False)
    env.reset(seed=seed)
    env.step(np.full(6, sign * big, dtype=np.float32))
    np.testing.assert_allclose(np.abs(env.reference.q_ref - env.robot.home), 0.05, atol=1e-9)


_FIELDS = {
    "interval": st.integers(-100, 0),
    "payload_kg": st.one_of(st.floats(5.0001, 1e6), st.floats(-1e6, -0.0001)),
    "goal_tolerance": st.floats(-10.0, 0.0),
    "physics_dt": st.floats(-1.0, 0.0),
    "noise_scale": st.floats(-10.0, -1e-9),
    "robot": st.text(min_size=1, max_size=8).filter(lambda s: s not in ("two_link", "ur5", "iiwa7")),
    "control_mode": st.text(min_size=1, max_size=8).filter(lambda s: s not in ("position", "velocity")),
}


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(sorted(_FIELDS)), data=st.data())
def test_every_invalid_configuration_is_refused_naming_the_field(field, data):
    value = data.draw(_FIELDS[field])
    try:
        validate(EnvConfig, {field: value}, "env config")
    except ConfigError as err:
        assert field in str(err)
    else:
        raise AssertionError(f"{field}={value!r} was accepted")
