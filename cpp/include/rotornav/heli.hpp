// The helicopter: a nonlinear six-degree-of-freedom model of a small conventional
// helicopter with first-order tip-path-plane flapping, its RK4 integrator, the linear
// model about a trim point, and one step of the integration-based inverse simulation.
//
// Frames (flight-dynamics convention, so the equations read as in the literature):
// body x forward, y right, z down; earth x along rotornav's x, y along rotornav's -y,
// z down. Euler angles psi, theta, phi in the z-y-x order; theta > 0 is nose up, phi > 0
// is right side down. The Python wrapper converts to rotornav's frames (z up, heading
// counter-clockwise).
#pragma once

#include <array>

namespace rotornav::heli {

// State: u v w (m/s), p q r (rad/s), psi theta phi (rad), beta0 beta1c beta1s (rad),
// x y z (m). beta1c > 0 tilts the disc forward, beta1s > 0 to the right.
constexpr int NS = 15;
// Controls (rad): theta0 collective, theta1c lateral cyclic (> 0 tilts the disc right),
// theta1s longitudinal cyclic (> 0 tilts it forward), theta_tr tail-rotor collective.
constexpr int NU = 4;
// Linear-model state: the first nine of the full state (no flapping, no position).
constexpr int NL = 9;
using State = std::array<double, NS>;
using Controls = std::array<double, NU>;
using Vec3 = std::array<double, 3>;

// Every value comes from the caller (rotornav's Python settings): the zeros are no defaults.
struct Params {
  double mass_kg = 0;
  double gravity = 0;
  double air_density = 0;
  // Main rotor (turns counter-clockwise seen from above).
  double radius_m = 0;
  double omega_rad_s = 0;
  double blades = 0;
  double chord_m = 0;
  double lift_slope = 0;  // per rad
  double profile_drag = 0;  // blade profile drag coefficient
  double induced_factor = 0;  // induced power over ideal momentum theory
  double lock_number = 0;  // aerodynamic over inertial flapping forces
  double hub_stiffness = 0;  // flapping spring, N m/rad
  double hub_height_m = 0;  // rotor hub above the centre of gravity
  // Body.
  double ixx = 0, iyy = 0, izz = 0;  // kg m^2
  double area_x = 0, area_y = 0, area_z = 0;  // fuselage drag areas, m^2
  // Tail rotor (thrust to the right balances the main rotor's torque).
  double tr_radius_m = 0;
  double tr_omega_rad_s = 0;
  double tr_blades = 0;
  double tr_chord_m = 0;
  double tr_arm_m = 0;  // behind the centre of gravity
  double tr_height_m = 0;  // above the centre of gravity
  // Stabiliser (the RC gyros and flybar): feedback added to the pilot's commands.
  double stab_kp = 0, stab_kq = 0, stab_kr = 0;  // rad of control per rad/s
  double stab_kphi = 0, stab_ktheta = 0;  // rad of control per rad
};

// What the rotor did during one evaluation of the model.
struct Rotor {
  double thrust_n = 0, induced_mps = 0, torque_nm = 0, power_w = 0;
  double tr_thrust_n = 0, tr_induced_mps = 0;
};

// Thrust T and induced velocity v_i of a rotor from blade-element theory (uniform
// inflow, untwisted blades) solved against momentum theory. k = B rho a c Omega R^2 / 4,
// tip = Omega R, w_n = velocity opposite the thrust (axial, through the disc, m/s),
// edge2 = squared in-plane speed, area = pi R^2, mu2 = squared advance ratio.
void rotor_thrust(double k, double tip, double theta, double w_n, double edge2, double area,
                  double rho, double mu2, double* thrust, double* induced);

// ds/dt at state s with controls c and wind (earth frame, m/s); fills rotor when given.
void derivatives(const Params& p, const State& s, const Controls& c, const Vec3& wind, State* ds,
                 Rotor* rotor = nullptr);

// One classic fourth-order Runge-Kutta step of dt seconds, controls and wind held.
void rk4_step(const Params& p, State* s, const Controls& c, const Vec3& wind, double dt);

// The linear model of the paper's eq. (7) about a trim point: d(ds)/dt = A ds + B du, with
// ds = s - s_trim, du = c - c_trim over the nine states u..phi, plus a constant rate
// `bias` that the controller estimates from what the model missed. Row-major.
//
// With `aero_only`, only the forces and moments are linear: the rates are the exact
// rigid-body terms (gravity, Coriolis, gyroscopic, Euler kinematics) of the current state
// plus f0 + a_aero ds + B du, where a_aero = A less the rigid-body terms' Jacobian at the
// trim and f0 = minus the rigid-body rates at the trim.
struct Linear {
  std::array<double, NL * NL> a{};
  std::array<double, NL * NU> b{};
  std::array<double, NL> s_trim{};
  Controls c_trim{};
  std::array<double, NL> bias{};
  bool aero_only = false;
  std::array<double, NL * NL> a_aero{};
  std::array<double, NL> f0{};
  double gravity = 0, ixx = 0, iyy = 0, izz = 0;  // set with aero_only (set_aero_only)
};

// The rigid-body part of the nine state rates: gravity over mass, Coriolis and gyroscopic
// terms, Euler kinematics; no aerodynamic force or moment.
void rigid_body_rates(double gravity, double ixx, double iyy, double izz, const double* s9, double* out);

// One RK4 step of dt seconds of the linear model on the nine states.
void linear_step(const Linear& m, std::array<double, NL>* s, const Controls& c, double dt);

// The inverse simulation's outputs h = (xdot_e, ydot_e, zdot_e, psi): the earth-frame
// velocity (wind-free, model frames) and the heading.
std::array<double, 4> outputs(const double* s9);

// Every value comes from the caller (rotornav's Python settings): the zeros are no defaults.
struct IsSettings {
  double step_s = 0;  // the controls are held over this
  int substeps = 0;  // integration steps inside it
  int max_iterations = 0;  // Newton iterations
  double tolerance = 0;  // ... until the weighted output residual is below this
  double fd_step = 0;  // finite-difference step on the controls, rad
  Controls weights_u{};      // smoothing: penalty on (c - c_prev)^2 per control (0 = exact)
  std::array<double, 4> weights_h{};  // output weights (s/m, s/m, s/m, 1/rad)
  Controls c_min{}, c_max{};  // control limits
};

struct IsResult {
  Controls controls{};
  std::array<double, 4> residual{};  // desired minus reached outputs at the step's end
  int iterations = 0;
  bool converged = false;
  std::array<bool, NU> saturated{};  // held at a limit
};

// Controls held over one step that bring the outputs at the step's end to `target`,
// starting from the full state s: Gauss-Newton with a finite-difference Jacobian,
// integrating the linear model (when `linear` is given) or the nonlinear one, with the
// controls kept within their limits (a saturated control is fixed, the others solve).
IsResult inverse_step(const Params& p, const Linear* linear, const State& s, const Controls& c_prev,
                      const std::array<double, 4>& target, const Vec3& wind, const IsSettings& is);

}  // namespace rotornav::heli
