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


def test_kalman_correction_takes_the_gain_share_of_an_innovation():
    """OnboardEstimate.correct_kalman against the Kalman update worked by hand. Position and
    velocity variances 1e-4 (1 cm, 1 cm/s), position-velocity covariance 5e-5 on each axis;
    the scan fixes x to 1 cm and y to 1 mm (information 1e4 and 1e6 per m^2). A (1, 2) cm
    innovation: gain 1e-4 / 2e-4 = 0.5 in x and 1e-4 / 1.01e-4 in y, velocity gain 5e-5 /
    2e-4 and 5e-5 / 1.01e-4; the heading is the match's. A 1 cm match floor adds 1e-4 to
    the measurement's variance: the x gain falls to 1e-4 / 3e-4."""
    from rotornav.control.estimator import OnboardEstimate
    from rotornav.geometry import Pose2
    from rotornav.vehicle.model import velocity

    ivs = InverseSimulation()
    base = ivs.trim.state

    def corrected(info, floor_m=0.0):
        est = OnboardEstimate(ivs.helicopter, base, kalman=(0.0, 0.0, floor_m, 0.0))
        est.cov = np.array([[1e-4, 0, 5e-5, 0], [0, 1e-4, 0, 5e-5], [5e-5, 0, 1e-4, 0], [0, 5e-5, 0, 1e-4]])
        p, v0 = est.pose, velocity(est.state).copy()
        fused = est.correct_kalman(Pose2(p.x + 0.01, p.y + 0.02, p.psi + 0.001), info)
        assert (est.pose.x, est.pose.y, est.pose.psi) == pytest.approx((fused.x, fused.y, fused.psi), abs=1e-12)
        return np.array([fused.x - p.x, fused.y - p.y, fused.psi - p.psi]), (velocity(est.state) - v0)[:2], est.cov

    move, dv, cov = corrected(np.diag([1e4, 1e6]))
    assert move == pytest.approx([0.005, 0.02 / 1.01, 0.001], abs=1e-12)
    assert dv == pytest.approx([0.01 * 0.25, 0.02 * 5e-5 / 1.01e-4], abs=1e-12)
    assert cov[0, 0] == pytest.approx(0.5e-4, rel=1e-9) and cov[2, 2] == pytest.approx(1e-4 - 5e-5 * 0.25, rel=1e-9)
    move, dv, _ = corrected(np.diag([1e4, 1e6]), floor_m=0.01)
    assert move[0] == pytest.approx(0.01 / 3, abs=1e-12) and dv[0] == pytest.approx(0.01 * 5e-5 / 3e-4, abs=1e-12)
    # No information along x (an aisle): x keeps the prediction, and so does vx.
    move, dv, _ = corrected(np.diag([0.0, 1e6]))
    assert abs(move[0]) < 1e-6 and abs(dv[0]) < 1e-6


def test_kalman_prediction_carries_the_covariance():
    """OnboardEstimate.predict with the Kalman covariance: P <- F P F' + Q over dt, F the
    constant-velocity step; from P = diag(1e-4) over 0.1 s with noise 1 mm and 1 cm/s per
    step, the x variance is 1e-4 + 0.01 * 1e-4 + 1e-6 and its covariance with vx 0.1 * 1e-4."""
    from rotornav.control.estimator import OnboardEstimate

    ivs = InverseSimulation()
    est = OnboardEstimate(ivs.helicopter, ivs.trim.state, kalman=(0.001, 0.01, 0.0, 0.0))
    est.cov = 1e-4 * np.eye(4)
    est.predict(ivs.trim.controls, 0.1)
    assert est.cov[0, 0] == pytest.approx(1e-4 + 0.01 * 1e-4 + 1e-6, rel=1e-12)
    assert est.cov[0, 2] == pytest.approx(1e-5, rel=1e-12)
    assert est.cov[2, 2] == pytest.approx(1e-4 + 1e-4, rel=1e-12)
