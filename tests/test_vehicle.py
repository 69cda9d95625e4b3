"""The helicopter model, trim and linear model, against theory and against themselves."""

import math

import numpy as np
import pytest

from rotornav import _core
from rotornav.config import VehicleSettings
from rotornav.vehicle import (
    Helicopter,
    TrimError,
    flip_frame,
    heading,
    linearize,
    position,
    trim,
    velocity,
)
from rotornav.vehicle.model import core_params, outputs

RHO, G = 1.225, 9.80665


@pytest.fixture(scope="module")
def heli():
    return Helicopter()


@pytest.fixture(scope="module")
def hover(heli):
    return trim(heli, 0.0)


def test_rotor_thrust_matches_closed_forms():
    # Hover (no axial or in-plane flow): blade element T = k (2/3 tip theta - v) and momentum
    # T = 2 rho A v^2 meet at the root of 2 rho A v^2 + k v - k wb = 0.
    k, tip, area = 0.5, 77.0, math.pi * 0.276**2
    theta = math.radians(5.0)
    t, v = _core_thrust(k, tip, theta, 0.0, 0.0, area)
    wb = 2.0 / 3.0 * tip * theta
    ra = 2 * RHO * area
    v_ref = (-k + math.sqrt(k * k + 4 * ra * k * wb)) / (2 * ra)
    assert v == pytest.approx(v_ref, rel=1e-9)
    assert t == pytest.approx(ra * v_ref**2, rel=1e-9)
    # Forward flight and climb: Glauert's momentum relation holds at the solution.
    for w_n, edge in ((-1.0, 0.0), (0.5, 3.0), (0.0, 6.0)):
        t, v = _core_thrust(k, tip, theta, w_n, edge**2, area)
        assert t == pytest.approx(ra * v * math.sqrt(edge**2 + (v - w_n) ** 2), rel=1e-8)


def _core_thrust(k, tip, theta, w_n, edge2, area):
    """Thrust and induced velocity of the model's main rotor set up for k, tip speed and area,
    flying with velocity w_n along the shaft (down) and sqrt(edge2) forward, no flapping."""
    p = core_params(VehicleSettings())  # the C++ struct holds zeros: the model's settings first
    p.air_density = RHO
    p.radius_m = math.sqrt(area / math.pi)
    p.omega_rad_s = tip / p.radius_m
    p.chord_m = k * 4 / (p.blades * RHO * p.lift_slope * p.omega_rad_s * p.radius_m**2)
    p.area_x = p.area_y = p.area_z = 0.0
    state = np.zeros(15)
    # Body moving down at -w_n relative to the air along the shaft, forward at edge.
    state[0], state[2] = math.sqrt(edge2), w_n
    _, rotor = _core.heli_derivatives(p, state, np.array([theta, 0, 0, 0.0]), np.zeros(3))
    return rotor["thrust_n"], rotor["induced_mps"]


def test_hover_trim_against_momentum_theory(heli, hover):
    s = hover.summary(heli)
    weight = 0.340 * G
    # Induced velocity within 5 % of momentum theory at the weight: sqrt(W / (2 rho A)) = 2.39 m/s.
    v_mt = math.sqrt(weight / (2 * RHO * math.pi * 0.276**2))
    assert v_mt == pytest.approx(2.39, abs=0.01)  # the issue rounds 2.385 up
    assert s["induced_velocity_mps"] == pytest.approx(v_mt, rel=0.05)
    # Thrust balances the weight plus the fuselage download in the downwash, 1/2 rho S_z v_i^2,
    # while its sideways part balances the tail rotor's thrust: within 1 %.
    download = 0.5 * RHO * heli.settings.drag_area_m2[2] * s["induced_velocity_mps"] ** 2
    expected = math.hypot(weight + download, s["tail_thrust_N"])
    assert s["thrust_N"] == pytest.approx(expected, rel=0.01)
    assert s["thrust_N"] == pytest.approx(weight, rel=0.03)  # the download is about 2 %
    # Yaw: the main rotor's torque is balanced by the tail rotor's thrust on its arm alone.
    assert s["rotor_torque_Nm"] == pytest.approx(s["tail_thrust_N"] * heli.settings.tail_arm_m, rel=1e-6)
    # Power = torque x rotor speed; ideal induced power T v_i is below it (profile power, kappa).
    assert s["rotor_power_W"] == pytest.approx(s["rotor_torque_Nm"] * heli.settings.omega_rad_s, rel=1e-9)
    assert s["thrust_N"] * s["induced_velocity_mps"] < s["rotor_power_W"]
    ds, _ = heli.derivatives(hover.state, hover.controls)
    assert np.abs(ds[:12]).max() < 1e-9  # every rate vanishes at trim


def test_trim_converges_from_hover_to_5_mps(heli):
    pitch = []
    for v in np.linspace(0.0, 5.0, 11):
        t = trim(heli, float(v))
        assert t.residual < 1e-9 and t.iterations <= 10
        assert np.linalg.norm(velocity(t.state)) == pytest.approx(v, abs=1e-9)
        pitch.append(t.state[7])
    # Forward flight needs the nose down, more so as drag grows with speed.
    assert all(np.diff(pitch) < 0)


def test_momentum_theory_in_forward_flight_against_glauerts_equation():
    """v = v_h^2 / sqrt(V^2 + v^2): the hover value at rest, the equation itself to 1e-12 at
    8 m/s, and T / (2 rho A V) once V is many times v_h (the high-speed limit, within 1 %)."""
    from rotornav.vehicle.trim import momentum_induced_velocity

    thrust, area = 3.33, math.pi * 0.276**2
    vh = math.sqrt(thrust / (2 * RHO * area))
    assert momentum_induced_velocity(thrust, RHO, area, 0.0) == pytest.approx(vh, rel=1e-12)
    v = momentum_induced_velocity(thrust, RHO, area, 8.0)
    assert v == pytest.approx(vh**2 / math.sqrt(64.0 + v * v), rel=1e-12) and v < vh
    fast = 30 * vh
    assert momentum_induced_velocity(thrust, RHO, area, fast) == pytest.approx(thrust / (2 * RHO * area * fast), rel=0.01)


def test_trim_refuses_bad_speed_and_names_a_failure():
    with pytest.raises(ValueError, match="trim speed"):
        trim(Helicopter(), -1.0)
    weak = Helicopter(VehicleSettings(rotor_speed_rpm=200.0))  # far too slow to lift 340 g
    with pytest.raises(TrimError, match=r"trim at 0.0 m/s .*residual"):
        trim(weak, 0.0, max_iterations=8)


def test_hover_is_heading_invariant(heli, hover):
    # Still air: the same trim holds at any heading and position.
    s = hover.state.copy()
    s[6], s[12:15] = 2.0, (3.0, -1.0, -2.0)
    ds, _ = heli.derivatives(s, hover.controls)
    assert np.abs(ds[:12]).max() < 1e-9
    assert heading(s) == -2.0 and np.allclose(position(s), (3.0, 1.0, 2.0))
    assert np.allclose(flip_frame(flip_frame([1.0, 2.0, 3.0])), [1.0, 2.0, 3.0])


def test_rk4_is_fourth_order(heli, hover):
    # Against a fine reference, halving the step divides the error by about 16.
    c = np.tile(hover.controls, (20, 1))
    c[:, 2] += math.radians(1.0)
    c[:, 1] += math.radians(0.5)
    ref = heli.simulate(hover.state, c, 0.05, 100)[-1]
    errors = [np.abs(heli.simulate(hover.state, c, 0.05, n)[-1] - ref).max() for n in (2, 4, 8)]
    ratios = errors[0] / errors[1], errors[1] / errors[2]
    assert all(10 < r < 40 for r in ratios), ratios
    # At the simulator's default step of 10 ms the error after 1 s is far below a micrometre.
    assert errors[-1] < 1e-6


def test_linear_model_matches_nonlinear_for_small_steps(heli, hover):
    # A step of 0.5 deg on each control, held 0.5 s from hover: the outputs (earth velocity,
    # heading) of the linear model stay within 5 % of the nonlinear model's response, and the
    # velocity mismatch halves when the step halves (second-order terms left out, nothing else).
    lin = linearize(heli, hover)
    h0 = outputs(hover.state[:9])
    for j in range(4):
        rel, rel_psi = [], []
        for step_deg in (0.5, 0.25):
            c = np.tile(hover.controls, (50, 1))
            c[:, j] += math.radians(step_deg)
            full = np.array([outputs(s) for s in heli.simulate(hover.state, c, 0.01, 1)[:, :9]])
            linear = np.array([outputs(s) for s in lin.simulate(hover.state[:9], c, 0.01, 1)])
            miss, response = np.abs(full - linear), np.abs(full - h0)
            rel.append(miss[:, :3].max() / response[:, :3].max())  # velocity, all three axes
            rel_psi.append(miss[:, 3].max() / max(response[:, 3].max(), 1e-3))
        assert rel[0] < 0.05 and rel_psi[0] < 0.05, (j, rel, rel_psi)
        assert 1.6 < rel[0] / rel[1] < 2.4, (j, rel)


def test_stabiliser_makes_hover_stable(heli):
    # The bare helicopter's hover has an unstable oscillation (as every helicopter's does);
    # the stabiliser the paper assumes removes it.
    bare = Helicopter(VehicleSettings(stabilizer="off"))
    assert linearize(bare, trim(bare, 0.0)).eigenvalues.real.max() > 0.05
    held = linearize(heli, trim(heli, 0.0)).eigenvalues
    assert held.real.max() < 1e-6  # the heading's pure integrator sits at 0


def test_bad_state_is_refused(heli, hover):
    with pytest.raises(ValueError, match="state must have 15 values"):
        heli.derivatives(np.zeros(3), hover.controls)
    bad = hover.state.copy()
    bad[0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        heli.derivatives(bad, hover.controls)
