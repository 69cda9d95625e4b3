"""How small could the mission's SLAM position error be? A bound from the sensors alone.

Flies one mission and, along its true trajectory, runs only the covariance of a Kalman
filter on position and ground velocity:
- its process noise is what the onboard model misses over one command step, measured in
  this flight: the model is flown from the true state with the command and compared with
  the true state one step later (gusts and command noise make the difference);
- each SLAM scan adds its Cramer-Rao information about the position from the true world: a
  perfect map, the laser's range noise, the heading known, and no information from edges
  (beams whose range jumps between neighbouring poses are left out).
The bound's sigma is printed beside the flight's own error, for the flight's filter.

    python benchmarks/filter_bound.py --world warehouse --world-seed 6 --seed 0 [--filter alpha-beta]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from rotornav.config import Settings
from rotornav.mission import fly_mission
from rotornav.sensors.laser import LaserRangeFinder
from rotornav.sim.simulator import Simulator
from rotornav.vehicle.model import position, velocity
from rotornav.world import generate


def position_information(world, laser: LaserRangeFinder, x: float, y: float, psi: float, step_m: float = 0.005) -> np.ndarray:
    """The 2 x 2 Cramer-Rao information (1/m^2) of one noiseless scan from (x, y, psi) about
    the position: sum of g g' / sigma^2 over the beams, g the range's gradient by central
    differences, sigma the range noise; beams that jump over an edge are left out."""
    s = laser.settings
    a = psi + laser.angles
    r0 = world.cast(x, y, a, s.range_max_m)
    rxp, rxm, ryp, rym = (world.cast(x + dx, y + dy, a, s.range_max_m)
                          for dx, dy in ((step_m, 0), (-step_m, 0), (0, step_m), (0, -step_m)))
    ok = np.isfinite(r0) & np.isfinite(rxp) & np.isfinite(rxm) & np.isfinite(ryp) & np.isfinite(rym)
    ok &= (np.abs(rxp - rxm) < 10 * step_m) & (np.abs(ryp - rym) < 10 * step_m) & (r0 > s.range_min_m)
    g = np.column_stack(((rxp - rxm) / (2 * step_m), (ryp - rym) / (2 * step_m)))[ok]
    g /= (s.range_noise * r0[ok])[:, None]
    return g.T @ g


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="warehouse", help="generator kind (default warehouse)")
    ap.add_argument("--world-seed", type=int, default=6, help="generator seed (default 6)")
    ap.add_argument("--seed", type=int, default=0, help="noise seed of the flight (default 0)")
    ap.add_argument("--filter", choices=("kalman", "alpha-beta"), default="kalman", help="mission.position_filter of the flight")
    args = ap.parse_args()
    settings = Settings.model_validate({"mission": {"position_filter": args.filter}})
    misses = []  # per command step: true minus predicted (vx, vy, x, y)
    step = Simulator.step

    def measured_step(sim, command, dt_s):  # the sim's own step, and the model's prediction of it
        before = sim.state.copy()
        done = step(sim, command, dt_s)
        predicted = sim.helicopter.simulate(before, np.asarray(command, float), dt_s, settings.control.substeps)[-1]
        misses.append(np.r_[velocity(sim.state)[:2] - velocity(predicted)[:2],
                            position(sim.state)[:2] - position(predicted)[:2]])
        return done

    Simulator.step = measured_step
    try:
        world = generate(args.world, args.world_seed)
        result = fly_mission(world, world.start, world.goal, settings, seed=args.seed)
    finally:
        Simulator.step = step
    miss = np.array(misses)
    q = np.zeros((4, 4))
    q[:2, :2], q[2:, 2:] = np.cov(miss[:, 2:].T), np.cov(miss[:, :2].T)
    dt = settings.control.step_s
    per_scan = round(1.0 / (settings.mission.slam_rate_hz * dt))
    f = np.eye(4)
    f[0, 2] = f[1, 3] = dt
    laser = LaserRangeFinder(settings.laser)
    cov = np.diag([1e-8, 1e-8, 1e-8, 1e-8])  # the start is known
    sigma = []
    for x, y, psi in result.slam_true[1:]:
        for _ in range(per_scan):
            cov = f @ cov @ f.T + q
        info = np.linalg.inv(cov)
        info[:2, :2] += position_information(world, laser, x, y, psi)
        cov = np.linalg.inv(info)
        sigma.append(math.sqrt(cov[0, 0] + cov[1, 1]))
    sigma = np.array(sigma) * 100
    error, _ = result.slam_errors()
    print(f"{args.world}-{args.world_seed}, noise seed {args.seed}: {result.outcome}")
    print("prediction's miss per command step (one sigma): velocity %.2f, %.2f cm/s; position %.2f, %.2f mm (x, y)"
          % (*(100 * np.sqrt(np.diag(q[2:, 2:]))), *(1000 * np.sqrt(np.diag(q[:2, :2])))))
    print(f"bound, position sigma: median {np.median(sigma):.2f} cm, max {sigma.max():.2f} cm")
    print(f"flown ({settings.mission.position_filter}): RMS {100 * math.sqrt(np.mean(error ** 2)):.2f} cm, max {100 * error.max():.2f} cm")


if __name__ == "__main__":
    main()
