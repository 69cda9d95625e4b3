"""The ADS-33 manoeuvres: their shapes against the paper's equations, and how they are flown."""

import math

import numpy as np
import pytest

from rotornav.config import Settings
from rotornav.maneuvers import fly, metrics, pirouette, slalom, trajectory


def test_slalom_shape():
    s = Settings().maneuver.slalom
    tr = slalom(s, 0.001)
    x, y = tr.position[:, 0], tr.position[:, 1]
    # Gates: y = -d at x = L and +d at x = 2L (the corrected eq. 9); the centreline at both ends.
    assert np.interp(s.length_m, x, y) == pytest.approx(-s.offset_m, abs=1e-4)
    assert np.interp(2 * s.length_m, x, y) == pytest.approx(s.offset_m, abs=1e-4)
    assert abs(y[tr.start]) < 1e-6 and abs(y[tr.end]) < 1e-6  # the samples nearest the ends
    # The velocities are the time derivatives of the positions (central differences, 1 ms).
    dydt = np.gradient(y, tr.t)
    assert np.abs(dydt[5:-5] - tr.velocity[5:-5, 1]).max() < 1e-3
    assert np.all(tr.velocity[:, 0] == s.speed_mps)
    # Heading along the path; y, slope and curvature vanish at both ends of the manoeuvre.
    assert np.allclose(np.tan(tr.heading), tr.velocity[:, 1] / tr.velocity[:, 0])
    accel = np.gradient(dydt, tr.t)
    for i in (tr.start, tr.end):
        assert abs(tr.velocity[i, 1]) < 1e-4 and abs(accel[i]) < 0.05


def test_pirouette_shape():
    s = Settings().maneuver.pirouette
    tr = pirouette(s, 0.001)
    cx, cy = tr.center
    r = np.hypot(tr.position[:, 0] - cx, tr.position[:, 1] - cy)
    assert np.abs(r - s.radius_m).max() < 1e-12  # always on the circle
    # The nose on the centre all the way (the corrected eq. 11).
    to_center = np.arctan2(cy - tr.position[:, 1], cx - tr.position[:, 0])
    assert np.abs(np.angle(np.exp(1j * (tr.heading - to_center)))).max() < 1e-9
    # Once round, clockwise seen from above (gamma = +1: first towards +y, heading falling), back over the start.
    assert tr.heading[-1] == pytest.approx(-2 * math.pi, abs=1e-9)
    assert np.allclose(tr.position[-1], tr.position[0], atol=1e-9)
    assert tr.position[tr.start + 50, 1] > 0
    # Speed: smooth steps from and to hover (eq. 10), V in between; velocity = d position / dt.
    speed = np.hypot(tr.velocity[:, 0], tr.velocity[:, 1])
    assert speed[tr.start] == 0 and speed[tr.end] == pytest.approx(0, abs=1e-6)
    assert speed.max() == pytest.approx(s.speed_mps)
    assert np.abs(np.gradient(tr.position[:, 0], tr.t)[5:-5] - tr.velocity[5:-5, 0]).max() < 1e-3
    assert tr.t[tr.end] - tr.t[tr.start] == pytest.approx(s.transition_s + 2 * math.pi * s.radius_m / s.speed_mps, abs=2e-3)


def test_pirouette_refuses_a_transition_longer_than_the_circle():
    s = Settings().maneuver.pirouette.model_copy(update={"transition_s": 20.0})
    with pytest.raises(ValueError, match="exceeds the circle"):
        pirouette(s, 0.1)


@pytest.mark.parametrize("name", ["slalom", "pirouette"])
def test_manoeuvre_tracking_without_disturbances(name):
    # The targets: position error RMS at most 2 cm, heading RMS at most 1 deg, no control
    # oscillating from step to step (at most 2 reversals in a row of 0.05 deg or more; a
    # ringing inverse flips every step), nothing saturated; ADS-33 desired performance met.
    settings = Settings()
    m = metrics(fly(trajectory(name, settings), settings), settings)
    assert m["completed"] and not m["saturated"]
    assert m["position_rms_m"] <= 0.02, m["position_rms_m"]
    assert m["heading_rms_deg"] <= 1.0, m["heading_rms_deg"]
    assert max(m["control_alternations"].values()) <= 2, m["control_alternations"]
    assert m["ads33_met"], m["ads33"]


@pytest.mark.parametrize("name", ["slalom", "pirouette"])
def test_manoeuvre_within_ads33_in_gusts_and_noise(name):
    # The paper's disturbances: gusts of 0.2 m/s on each axis and 2 % command noise; three
    # seeds each, every one within the Froude-scaled ADS-33 desired tolerances.
    settings = Settings()
    settings.maneuver.wind_sigma_mps, settings.maneuver.command_noise = 0.2, 0.02
    traj = trajectory(name, settings)
    for seed in (1, 2, 3):
        m = metrics(fly(traj, settings, np.random.default_rng(seed)), settings)
        assert m["ads33_met"], (seed, m["ads33"])
        assert m["position_rms_m"] <= 0.03, (seed, m["position_rms_m"])


def test_a_manoeuvre_too_tight_is_reported():
    # A slalom with 1.5 m gates 5 m apart at 5.7 m/s needs some 1.4 g sideways: the cyclic
    # saturates and the flight says which control and when.
    settings = Settings()
    settings.maneuver.slalom.offset_m = 1.5
    flight = fly(trajectory("slalom", settings), settings)
    assert flight.saturation and {c for _, c in flight.saturation} >= {"theta1c"}
    m = metrics(flight, settings)
    assert not m["ads33_met"] and m["saturated"][0]["t_s"] > 0.5
