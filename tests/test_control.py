"""The inverse simulation, the limiter and the disturbances."""

import math

import numpy as np
import pytest

from rotornav.config import CONTROL_NAMES, ControlSettings
from rotornav.control import InverseSimulation, Limiter, tracking_target
from rotornav.sim import Disturbances
from rotornav.vehicle.model import flip_frame, outputs


def _outputs_rotornav(state):
    h = outputs(state[:9])
    return np.concatenate((flip_frame(h[:3]), [-h[3]]))


@pytest.mark.parametrize("model, tol_deg", [("nonlinear", 1e-3), ("linear-aero", 0.05), ("linear", 0.05)])
def test_inverse_simulation_reproduces_known_commands(model, tol_deg):
    # Fly smooth recorded commands (trim plus 0.5 deg sines, 10 Hz, 3 s) forward on the
    # nonlinear model; invert the outputs it reached, step by step from the same start.
    # The nonlinear inverse must give the commands back to Newton's tolerance; the linear ones
    # to the linear model's own error (about 3 % of the 0.5 deg excursions, see test_vehicle).
    ivs = InverseSimulation(control=ControlSettings(model=model, horizon_steps=1, smoothing=0.0, bias_gain=0.0))
    heli, start = ivs.helicopter, ivs.trim
    t = np.arange(30) * 0.1
    phases = np.random.default_rng(3).uniform(0, 2 * math.pi, 4)
    recorded = start.controls + np.radians(0.5 * np.sin(1.3 * t[:, None] + phases))
    flown = heli.simulate(start.state, recorded, 0.1, 10)
    state, previous, got = start.state.copy(), start.controls.copy(), []
    for k in range(len(t)):
        step = ivs.step(state, previous, _outputs_rotornav(flown[k + 1]))
        assert step.converged and not step.saturated
        got.append(step.controls)
        previous = step.controls
        state = heli.simulate(state, step.controls, 0.1, 10)[-1]
    assert np.degrees(np.abs(np.array(got) - recorded).max()) < tol_deg


def test_saturated_control_is_held_and_named():
    # From hover, a climb of 3 m/s within one step (30 m/s^2) is beyond the collective: it stops
    # at its 15 deg limit and the other controls still hold the heading and the horizontal
    # velocity (within 1 cm/s and 1 deg).
    ivs = InverseSimulation(control=ControlSettings(horizon_steps=1))
    step = ivs.step(ivs.trim.state, ivs.trim.controls, np.array([0.0, 0.0, 3.0, 0.0]))
    assert step.saturated == ("theta0",)
    assert step.controls[0] == pytest.approx(math.radians(15.0))
    assert np.all(np.abs(step.residual[[0, 1]]) < 0.01) and abs(step.residual[3]) < math.radians(1.0)
    assert step.residual[2] > 0.2  # what could not be reached is reported
    # A third of that climb is within reach: nothing saturates and the outputs are met.
    ivs.reset()  # a new start: the last step's controls were not flown
    step = ivs.step(ivs.trim.state, ivs.trim.controls, np.array([0.0, 0.0, 1.0, 0.0]))
    assert step.saturated == () and np.abs(step.residual[:3]).max() < 0.01


def test_inverse_simulation_refuses_bad_target():
    ivs = InverseSimulation()
    with pytest.raises(ValueError, match="target must be 4 finite values"):
        ivs.step(ivs.trim.state, ivs.trim.controls, [0.0, np.nan, 0.0, 0.0])


def test_limiter_rates_then_ranges():
    lim = Limiter(ControlSettings())
    prev = np.radians([5.0, 0.0, 0.0, 10.0])
    want = np.radians([40.0, -1.0, 3.0, -50.0])
    got = np.degrees(lim(want, prev, 0.1))
    # theta0: 200 deg/s for 0.1 s allows +20 -> 25, then its range caps it at 15.
    # theta1c, theta1s: within rate and range, unchanged. theta_tr: -40 by rate, -10 by range.
    assert got == pytest.approx([15.0, -1.0, 3.0, -10.0])
    assert lim.clipped(want, np.radians(got)) == ["theta0", "theta_tr"]
    got = np.degrees(lim(np.radians([5.0, 8.0, 0.0, 10.0]), prev, 0.01))  # 200 deg/s for 10 ms
    assert got[1] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="dt_s"):
        lim(want, prev, 0.0)


def test_control_settings_refuse_bad_limits():
    with pytest.raises(ValueError, match="lower limit must be below"):
        ControlSettings(limits_deg={"theta0": (5.0, 1.0), "theta1c": (-8, 8), "theta1s": (-8, 8), "theta_tr": (-10, 30)})
    with pytest.raises(ValueError, match="needs exactly the controls"):
        ControlSettings(rates_deg_s={"theta0": 100.0})


def test_disturbances_have_the_stated_spread():
    rng = np.random.default_rng(0)
    d = Disturbances(wind_sigma_mps=0.2, command_noise=0.02, command_noise_deg=0.5)
    gusts = np.array([d.wind(rng) for _ in range(20000)])
    assert gusts.std(axis=0) == pytest.approx([0.2] * 3, rel=0.03)  # 20000 draws: 0.5 % sigma of the std
    c = np.radians([5.0, -1.0, 2.0, 12.0])
    noise = np.array([d.noisy(c, rng) - c for _ in range(20000)])
    expected = 0.02 * np.abs(c) + math.radians(0.5)
    assert noise.std(axis=0) == pytest.approx(expected, rel=0.03)
    assert np.abs(noise.mean(axis=0)).max() < 4 * expected.max() / math.sqrt(20000)
    quiet = Disturbances()
    assert np.all(quiet.noisy(c, rng) == c) and np.all(quiet.wind(rng) == 0)
    with pytest.raises(ValueError, match="command_noise"):
        Disturbances(command_noise=-0.1)


def test_tracking_target_closes_the_position_error():
    # On the trajectory and at its velocity: the target is the desired velocity itself.
    t = tracking_target([1, 2, 3], [1, 0, 0], [1.2, 2, 3], [1, 0, 0], 0.3, 0.2, 0.5)
    assert t == pytest.approx([1, 0, 0, 0.3])
    # 10 cm behind in y, standing still: 0.1 / 0.5 = 0.2 m/s more towards it.
    t = tracking_target([0, 0, 0], [0, 0, 0], [0, 0.1, 0], [0, 0, 0], 0.0, 0.2, 0.5)
    assert t == pytest.approx([0, 0.2, 0, 0])
    assert len(CONTROL_NAMES) == 4


def test_estimate_velocity_takes_only_the_scans_share_of_an_innovation():
    """OnboardEstimate.correct: the position becomes the SLAM pose either way; the velocity
    gains velocity_gain x (share @ innovation) / dt. Analytic: a 1 cm x 2 cm innovation over
    0.2 s at gain 0.3 adds (1.5, 3) cm/s with no share or the identity, (0, 3) cm/s when the
    scan made none of the x move (share diag(0, 1))."""
    from rotornav.control.estimator import OnboardEstimate
    from rotornav.geometry import Pose2
    from rotornav.vehicle.model import velocity

    ivs = InverseSimulation()
    base = ivs.trim.state

    def corrected(share):
        est = OnboardEstimate(ivs.helicopter, base, velocity_gain=0.3)
        p = est.pose
        v0 = velocity(est.state).copy()
        est.correct(Pose2(p.x + 0.01, p.y + 0.02, p.psi), 0.2, share)
        assert (est.pose.x, est.pose.y) == pytest.approx((p.x + 0.01, p.y + 0.02), abs=1e-12)
        return (velocity(est.state) - v0)[:2]

    assert corrected(None) == pytest.approx([0.015, 0.03], abs=1e-12)
    assert corrected(np.eye(2)) == pytest.approx([0.015, 0.03], abs=1e-12)
    assert corrected(np.diag([0.0, 1.0])) == pytest.approx([0.0, 0.03], abs=1e-12)
