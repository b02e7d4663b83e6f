"""Sensors: encoder quantization, seeded noise, the filtered backward difference (book §1.4.2).

v_k = [(p_k − p_{k−1})/T + α v_{k−1}] / (1 + α), v_0 = 0: unit DC gain, pole α/(1+α).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.sim import Sensors

T = 0.01


def read_sequence(sensors: Sensors, positions, velocities=None, period=T):
    state = sensors.start(np.shape(positions)[1])
    velocities = np.zeros_like(positions) if velocities is None else velocities
    out = [state.read(p, v, period) for p, v in zip(positions, velocities, strict=True)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def test_default_sensors_measure_exactly():
    q, qd = np.array([0.1234, -2.5]), np.array([0.3, 0.4])
    p, v = Sensors().start(2).read(q, qd, T)
    np.testing.assert_array_equal(p, q)
    np.testing.assert_array_equal(v, qd)
    assert Sensors().step is None


@given(st.floats(-10, 10, allow_nan=False), st.integers(1, 100_000))
def test_quantization_rounds_to_the_nearest_count(q, counts):
    step = 2 * math.pi / counts
    p, _ = Sensors(counts_per_revolution=counts).start(1).read(np.array([q]), np.zeros(1), T)
    ticks = p[0] / step
    assert abs(ticks - round(ticks)) < 1e-9 * max(1.0, abs(ticks))
    assert abs(p[0] - q) <= step / 2 * (1 + 1e-9)


def test_resolution_sets_the_step_in_joint_units():
    assert Sensors(resolution=1e-4).step == 1e-4
    assert Sensors(counts_per_revolution=4, resolution=1e-4).step == 1e-4
    assert Sensors(counts_per_revolution=4).step == pytest.approx(math.pi / 2)
    p, _ = Sensors(resolution=0.25).start(3).read(np.array([0.1, 0.13, -0.38]), np.zeros(3), T)
    np.testing.assert_array_equal(p, [0.0, 0.25, -0.5])


def test_noise_is_reproducible_by_seed_and_has_the_stated_deviation():
    q = np.zeros((4000, 2))
    a = read_sequence(Sensors(position_noise=0.01, velocity_noise=0.1, seed=3), q)
    b = read_sequence(Sensors(position_noise=0.01, velocity_noise=0.1, seed=3), q)
    c = read_sequence(Sensors(position_noise=0.01, velocity_noise=0.1, seed=4), q)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.any(a[0] == c[0])
    assert np.std(a[0]) == pytest.approx(0.01, rel=0.05)
    assert np.std(a[1]) == pytest.approx(0.1, rel=0.05)
    assert abs(np.mean(a[0])) < 0.001


def test_noise_is_added_after_quantization():
    sensors = Sensors(resolution=1.0, position_noise=1e-6, seed=0)
    p, _ = read_sequence(sensors, np.full((50, 1), 0.3))
    assert np.all(np.abs(p) < 1e-5) and np.any(p != 0.0)


@pytest.mark.parametrize("alpha", [0.0, 0.1, 1.0, 4.0])
def test_difference_velocity_of_a_ramp(alpha):
    """q = 0.2 + w kT: v_0 = 0, then v_k = w(1 − p^k), p = α/(1+α); α = 0 is exact at k = 1."""
    w = -1.3
    k = np.arange(30)
    q = (0.2 + w * k * T)[:, None]
    _, v = read_sequence(Sensors(velocity="difference", filter_alpha=alpha), q)
    p = alpha / (1 + alpha)
    np.testing.assert_allclose(v[:, 0], w * (1 - p**k), rtol=1e-9, atol=1e-12)
    assert v[0, 0] == 0.0


@pytest.mark.parametrize("alpha", [0.25, 1.0, 3.0])
def test_difference_velocity_step_response_has_pole_alpha_over_one_plus_alpha(alpha):
    """A unit position step at k = 1: v_1 = 1/(T(1+α)), then v_{k+1} = p v_k, p = α/(1+α)."""
    q = np.zeros((12, 1))
    q[1:] = 1.0
    _, v = read_sequence(Sensors(velocity="difference", filter_alpha=alpha), q)
    p = alpha / (1 + alpha)
    assert v[0, 0] == 0.0
    assert v[1, 0] == pytest.approx(1.0 / (T * (1 + alpha)), rel=1e-12)
    np.testing.assert_allclose(v[2:, 0] / v[1:-1, 0], p, rtol=1e-12)


def test_difference_velocity_ignores_the_plant_velocity_and_uses_quantized_positions():
    step = 0.01
    q = np.array([[0.0], [0.004], [0.012], [0.026]])
    qd = np.full_like(q, 99.0)
    p, v = read_sequence(Sensors(resolution=step, velocity="difference"), q, qd)
    np.testing.assert_allclose(p[:, 0], [0.0, 0.0, 0.01, 0.03])
    np.testing.assert_allclose(v[:, 0], [0.0, 0.0, 1.0, 2.0])


def test_difference_velocity_needs_a_period():
    with pytest.raises(ValueError, match="needs a digital controller"):
        Sensors(velocity="difference").start(1).read(np.zeros(1), np.zeros(1), None)


@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(counts_per_revolution=0), "counts_per_revolution must be a positive integer"),
        (dict(counts_per_revolution=10.5), "counts_per_revolution must be a positive integer"),
        (dict(resolution=0.0), "resolution must be > 0"),
        (dict(resolution=math.inf), "resolution must be > 0"),
        (dict(position_noise=-1.0), "position_noise must be >= 0"),
        (dict(velocity_noise=math.nan), "velocity_noise must be >= 0"),
        (dict(filter_alpha=-0.1), "filter_alpha must be >= 0"),
        (dict(velocity="tachometer"), "velocity must be 'measured' or 'difference'"),
    ],
)
def test_bad_sensor_settings_are_refused(settings, message):
    with pytest.raises(ValueError, match=message):
        Sensors(**settings)
