"""The PID law and the increment references, on cases whose answer is known by hand."""

import numpy as np
import pytest

from pathtrack.control import ControlMode, IncrementalReference, PIDController
from pathtrack.robots.spec import PIDGains


def make_pid(kp=10.0, ki=0.0, kd=1.0, limit=100.0, dt=0.01):
    return PIDController(PIDGains((kp,), (ki,), (kd,)), np.array([limit]), dt)


def test_pid_law_by_hand():
    pid = make_pid(kp=10.0, ki=2.0, kd=1.0)
    pid.reset(np.array([0.0]))
    pid.set_goal(np.array([0.5]), np.array([0.2]))
    # tau = 10 * 0.5 + 2 * 0 + 1 * (0.2 - 0.1); then the integral holds 0.5 * 0.01.
    assert pid.run_controller(np.array([0.0]), np.array([0.1]))[0] == pytest.approx(5.1)
    assert pid.integral[0] == pytest.approx(0.005)
    assert pid.run_controller(np.array([0.0]), np.array([0.1]))[0] == pytest.approx(5.1 + 2 * 0.005)


def test_torque_saturates_and_integral_does_not_wind_up():
    pid = make_pid(kp=1000.0, ki=100.0, kd=0.0, limit=50.0)
    pid.reset(np.array([0.0]))
    pid.set_goal(np.array([1.0]))
    for _ in range(1000):
        tau = pid.run_controller(np.array([0.0]), np.array([0.0]))
        assert tau[0] == pytest.approx(50.0)
    # Pinned at the limit in the error's direction: no accumulation at all.
    assert pid.integral[0] == 0.0
    # An integral that could grow is still bounded so that Ki * integral <= the torque limit.
    slow = make_pid(kp=0.0, ki=100.0, kd=0.0, limit=50.0)
    slow.reset(np.array([0.0]))
    slow.set_goal(np.array([1.0]))
    for _ in range(10_000):
        slow.run_controller(np.array([0.0]), np.array([0.0]))
    assert 100.0 * slow.integral[0] == pytest.approx(50.0)


def test_position_increments_accumulate_and_clamp_to_limits():
    ref = IncrementalReference("position", 0.05, np.array([-1.0, -1.0]), np.array([1.0, 0.06]), np.array([2.0, 2.0]))
    ref.reset(np.array([0.0, 0.0]))
    ref.apply(np.array([1.0, 1.0]))
    ref.apply(np.array([0.5, 3.0]))  # an over-range action is clipped to +-1
    np.testing.assert_allclose(ref.q_ref, [0.075, 0.06])
    np.testing.assert_allclose(ref.dq_ref, [0.0, 0.0])


def test_velocity_increments_integrate_and_anchor_to_the_measured_angles():
    lim = np.array([3.0])
    ref = IncrementalReference(ControlMode.VELOCITY, 0.8, np.array([-10.0]), np.array([10.0]), lim)
    ref.reset(np.array([0.0]))
    ref.apply(np.array([0.5]), q_measured=np.array([0.3]))
    assert ref.dq_ref[0] == pytest.approx(0.4) and ref.q_ref[0] == pytest.approx(0.3)
    for _ in range(25):
        ref.advance(0.002)
    assert ref.q_ref[0] == pytest.approx(0.3 + 0.4 * 0.05)
    for _ in range(10):
        ref.apply(np.array([1.0]), q_measured=np.array([0.0]))
    assert ref.dq_ref[0] == pytest.approx(3.0)  # the velocity limit
    # anchor='reference' keeps integrating across steps instead.
    kept = IncrementalReference("velocity", 0.8, np.array([-10.0]), np.array([10.0]), lim, anchor="reference")
    kept.reset(np.array([0.0]))
    kept.apply(np.array([0.5]), q_measured=np.array([0.3]))
    assert kept.q_ref[0] == 0.0
    with pytest.raises(ValueError, match="anchor"):
        IncrementalReference("velocity", 0.8, np.array([-1.0]), np.array([1.0]), lim, anchor="floating")


def test_velocity_reference_stops_at_a_joint_limit():
    ref = IncrementalReference("velocity", 0.8, np.array([-0.1]), np.array([0.1]), np.array([3.0]))
    ref.reset(np.array([0.0]))
    ref.apply(np.array([1.0]))
    for _ in range(100):
        ref.advance(0.002)
    assert ref.q_ref[0] == pytest.approx(0.1) and ref.dq_ref[0] == 0.0
