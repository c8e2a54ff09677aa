"""Tracking metrics against answers worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pathtrack.metrics import (
    along_across_errors,
    contact_steps,
    final_distance,
    max_tracking_error,
    mean_path_deviation,
    mean_tracking_error,
    mechanical_energy,
    path_deviation,
    smoothness,
    tracking_errors,
)


def _line(n: int = 11) -> np.ndarray:
    return np.column_stack((np.linspace(0.0, 1.0, n), np.zeros(n), np.zeros(n)))


# ------------------------------------------------------------------ time-indexed tracking error
def test_constant_offset_gives_that_error_everywhere():
    desired = _line()
    offset = np.array([0.03, 0.0, 0.04])  # |offset| = 0.05
    achieved = desired + offset
    np.testing.assert_allclose(tracking_errors(achieved, desired), 0.05, rtol=0, atol=1e-15)
    assert mean_tracking_error(achieved, desired) == pytest.approx(0.05, abs=1e-15)
    assert max_tracking_error(achieved, desired) == pytest.approx(0.05, abs=1e-15)


def test_mean_and_max_of_varying_errors():
    desired = np.zeros((4, 2))
    achieved = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.2], [0.3, 0.4]])  # errors 0, 0.1, 0.2, 0.5
    assert mean_tracking_error(achieved, desired) == pytest.approx(0.2)
    assert max_tracking_error(achieved, desired) == pytest.approx(0.5)


def test_tracking_error_shape_mismatch_is_explained():
    with pytest.raises(ValueError, match=r"achieved has shape \(11, 3\) but desired has shape \(10, 3\)"):
        tracking_errors(_line(11), _line(10))
    with pytest.raises(ValueError, match=r"\(T, d\)"):
        tracking_errors(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="row 2 is not finite"):
        tracking_errors(np.array([[0.0], [0.0], [np.nan]]), np.zeros((3, 1)))


# ------------------------------------------------------------------ geometric path deviation
def test_error_behind_and_beside_a_straight_path_splits_by_hand():
    # The desired point moves +x at 1 cm a step; the arm is 3 mm behind and 4 mm to the side (+y).
    desired = np.stack([0.01 * np.arange(5), np.zeros(5), np.zeros(5)], axis=1)
    achieved = desired + [-0.003, 0.004, 0.0]
    along, across = along_across_errors(achieved, desired)
    np.testing.assert_allclose(along, -0.003, atol=1e-9)  # behind: negative, a lag
    np.testing.assert_allclose(across, 0.004, atol=1e-9)
    np.testing.assert_allclose(along**2 + across**2, tracking_errors(achieved, desired) ** 2, atol=1e-15)


def test_error_split_on_a_circle_and_after_the_path_ends():
    # Counter-clockwise on the unit circle: the direction of motion at angle t is (-sin t, cos t).
    t = np.linspace(0.0, np.pi / 2, 91)
    desired = np.stack([np.cos(t), np.sin(t)], axis=1)
    ahead = desired + 0.002 * np.stack([-np.sin(t), np.cos(t)], axis=1)
    along, across = along_across_errors(ahead, desired)
    np.testing.assert_allclose(along[1:-1], 0.002, rtol=1e-3)  # central differences: tangent up to O(dt^2)
    assert across[1:-1].max() < 1e-5
    # A path that has stopped has no direction: the whole error is across it.
    parked = np.vstack([desired[-1:]] * 4)
    along, across = along_across_errors(parked + [0.0, 0.005], parked)
    np.testing.assert_allclose(along, 0.0, atol=1e-12)
    np.testing.assert_allclose(across, 0.005, atol=1e-12)
    with pytest.raises(ValueError, match="must match"):
        along_across_errors(desired[:3], desired[:4])


def test_points_on_the_polyline_have_zero_deviation():
    polyline = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    on_it = np.array([[0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.7, 0.0], [1.0, 1.0, 0.0]])
    np.testing.assert_allclose(path_deviation(on_it, polyline), 0.0, atol=1e-15)


def test_point_above_a_segment_and_beyond_an_end():
    polyline = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    points = np.array(
        [
            [0.5, 0.0, 0.1],  # 0.1 above the first segment
            [-0.3, 0.4, 0.0],  # beyond the first vertex: distance to it is 0.5
            [0.9, 0.5, 0.0],  # 0.1 from the second segment (x = 1)
        ]
    )
    np.testing.assert_allclose(path_deviation(points, polyline), [0.1, 0.5, 0.1], atol=1e-12)
    assert mean_path_deviation(points, polyline) == pytest.approx(0.7 / 3)


def test_path_deviation_is_time_free_and_handles_degenerate_polylines():
    polyline = _line(5)
    lagging = np.repeat(polyline[:1], 5, axis=0)  # stuck at the start: big tracking error, zero deviation
    np.testing.assert_allclose(path_deviation(lagging, polyline), 0.0)
    repeated = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])  # a zero-length segment
    np.testing.assert_allclose(path_deviation(np.array([[0.5, 0.2]]), repeated), [0.2])
    np.testing.assert_allclose(path_deviation(np.array([[3.0, 4.0]]), np.zeros((1, 2))), [5.0])


def test_path_deviation_dimension_mismatch():
    with pytest.raises(ValueError, match="3-D but path_points are 2-D"):
        path_deviation(_line(), np.zeros((4, 2)))


def test_path_deviation_matches_brute_force_in_chunks(monkeypatch):
    import pathtrack.metrics.tracking as tracking

    monkeypatch.setattr(tracking, "_CHUNK_ELEMENTS", 7)  # force many chunks
    rng = np.random.default_rng(3)
    polyline = rng.normal(size=(6, 3))
    points = rng.normal(size=(9, 3))
    dense = np.concatenate([np.linspace(a, b, 20001) for a, b in zip(polyline[:-1], polyline[1:])])
    brute = np.linalg.norm(points[:, None, :] - dense[None, :, :], axis=2).min(axis=1)
    np.testing.assert_allclose(path_deviation(points, polyline), brute, atol=1e-3)
    assert np.all(path_deviation(points, polyline) <= brute + 1e-12)


# ------------------------------------------------------------------ final distance
def test_final_distance_uses_the_last_point():
    achieved = np.array([[9.0, 9.0, 9.0], [1.0, 2.0, 2.0]])
    assert final_distance(achieved, np.zeros(3)) == pytest.approx(3.0)
    with pytest.raises(ValueError, match=r"goal must have shape \(3,\)"):
        final_distance(achieved, np.zeros(2))


# ------------------------------------------------------------------ smoothness (Table 5)
def test_straight_line_is_perfectly_smooth():
    assert smoothness(_line(50)) == pytest.approx(0.0, abs=1e-12)


def test_l_shaped_track():
    track = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]])  # turns 0, pi/2, 0
    assert smoothness(track) == pytest.approx(np.mean([0.0, math.pi / 2, 0.0]))


def test_reversal_and_rest_segments():
    there_and_back = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert smoothness(there_and_back) == pytest.approx(math.pi)
    # A pause (repeated point) is skipped: the turn is measured between the moving segments.
    with_pause = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert smoothness(with_pause) == pytest.approx(math.pi / 2)
    tiny_jitter = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1e-12], [2.0, 1e-12]])
    assert smoothness(tiny_jitter, min_segment=1e-9) == pytest.approx(0.0, abs=1e-9)


def test_too_short_tracks_are_smooth():
    assert smoothness(np.zeros((1, 3))) == 0.0
    assert smoothness(np.array([[0.0, 0.0], [1.0, 0.0]])) == 0.0
    assert smoothness(np.zeros((10, 3))) == 0.0  # never moves


def test_circle_smoothness_is_the_step_angle():
    n = 37
    angles = np.linspace(0.0, math.pi, n)
    arc = np.column_stack((np.cos(angles), np.sin(angles)))
    assert smoothness(arc) == pytest.approx(math.pi / (n - 1))


# ------------------------------------------------------------------ energy (Eq. 16-18)
def test_constant_torque_times_constant_speed():
    steps, dt = 500, 0.002  # 1 s
    torques = np.full((steps, 2), [2.0, 3.0])
    speeds = np.full((steps, 2), [0.5, 1.0])
    net, absolute = mechanical_energy(torques, speeds, dt)
    assert net == pytest.approx((2.0 * 0.5 + 3.0 * 1.0) * steps * dt)  # tau * omega * T per joint
    assert absolute == pytest.approx(net)


def test_negative_power_cancels_in_net_not_in_absolute():
    dt = 0.01
    torques = np.array([[1.0, 1.0], [1.0, 1.0]])
    speeds = np.array([[2.0, -2.0], [1.0, -3.0]])  # power (2, -2), (1, -3)
    net, absolute = mechanical_energy(torques, speeds, dt)
    assert net == pytest.approx(-2.0 * dt)
    assert absolute == pytest.approx(8.0 * dt)


def test_energy_input_checks():
    with pytest.raises(ValueError, match=r"torques have shape \(3, 2\) but joint_velocities have shape \(3, 3\)"):
        mechanical_energy(np.zeros((3, 2)), np.zeros((3, 3)), 0.01)
    with pytest.raises(ValueError, match="dt must be a positive"):
        mechanical_energy(np.zeros((3, 2)), np.zeros((3, 2)), 0.0)


# ------------------------------------------------------------------ contacts
def test_contact_steps_counts_steps_not_contacts():
    assert contact_steps(np.array([0, 2, 0, 1, 5, 0])) == 3
    assert contact_steps(np.array([], dtype=int)) == 0
    with pytest.raises(ValueError, match="1-D"):
        contact_steps(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="non-negative"):
        contact_steps(np.array([0, -1]))
