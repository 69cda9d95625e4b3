#include "rotornav/heli.hpp"

#include <algorithm>
#include <cmath>

namespace rotornav::heli {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// Solves the n x n system m x = rhs in place (partial pivoting); false when singular.
bool solve(int n, double* m, double* rhs) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(m[r * n + c]) > std::fabs(m[piv * n + c])) piv = r;
    if (std::fabs(m[piv * n + c]) < 1e-300) return false;
    if (piv != c) {
      for (int k = 0; k < n; ++k) std::swap(m[c * n + k], m[piv * n + k]);
      std::swap(rhs[c], rhs[piv]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double f = m[r * n + c] / m[c * n + c];
      for (int k = c; k < n; ++k) m[r * n + k] -= f * m[c * n + k];
      rhs[r] -= f * rhs[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    double v = rhs[c];
    for (int k = c + 1; k < n; ++k) v -= m[c * n + k] * rhs[k];
    rhs[c] = v / m[c * n + c];
  }
  return true;
}

}  // namespace

void rotor_thrust(double k, double tip, double theta, double w_n, double edge2, double area,
                  double rho, double mu2, double* thrust, double* induced) {
  // Blade element: T = k (2/3 tip theta (1 + 3/2 mu^2) + w_n - v_i).
  // Momentum (Glauert): T = 2 rho A v_i sqrt(edge^2 + (v_i - w_n)^2).
  const double wb = (2.0 / 3.0) * tip * theta * (1.0 + 1.5 * mu2) + w_n;
  const double ra = 2.0 * rho * area;
  // Start from the static solution of ra v^2 = k (wb - v), sign kept for negative thrust.
  const double mag = std::fabs(wb);
  double v = std::copysign((-k + std::sqrt(k * k + 4.0 * ra * k * mag)) / (2.0 * ra), wb);
  for (int it = 0; it < 30; ++it) {
    const double d = v - w_n;
    const double root = std::sqrt(edge2 + d * d + 1e-12);
    const double f = ra * v * root - k * (wb - v);
    const double df = ra * (root + v * d / root) + k;
    double step = f / (std::fabs(df) > 1e-9 ? df : 1e-9);
    // Newton may overshoot in steep descent, where momentum theory has a fold.
    const double cap = 0.5 * (std::fabs(v) + 0.1);
    step = std::clamp(step, -cap, cap);
    v -= step;
    if (std::fabs(step) < 1e-12) break;
  }
  *induced = v;
  *thrust = k * (wb - v);
}

void derivatives(const Params& p, const State& s, const Controls& c, const Vec3& wind, State* ds,
                 Rotor* rotor) {
  const double u = s[0], v = s[1], w = s[2], pr = s[3], qr = s[4], rr = s[5];
  const double psi = s[6], th = s[7], ph = s[8], b0 = s[9], b1c = s[10], b1s = s[11];
  const double cps = std::cos(psi), sps = std::sin(psi), cth = std::cos(th), sth = std::sin(th);
  const double cph = std::cos(ph), sph = std::sin(ph);
  // Body to earth rotation, z-y-x Euler angles.
  const double r00 = cth * cps, r01 = sph * sth * cps - cph * sps, r02 = cph * sth * cps + sph * sps;
  const double r10 = cth * sps, r11 = sph * sth * sps + cph * cps, r12 = cph * sth * sps - sph * cps;
  const double r20 = -sth, r21 = sph * cth, r22 = cph * cth;
  // Velocity relative to the air, body frame.
  const double ua = u - (r00 * wind[0] + r10 * wind[1] + r20 * wind[2]);
  const double va = v - (r01 * wind[0] + r11 * wind[1] + r21 * wind[2]);
  const double wa = w - (r02 * wind[0] + r12 * wind[1] + r22 * wind[2]);

  // The stabiliser adds rate and attitude feedback to the pilot's cyclic and tail commands.
  const double th0 = c[0];
  const double th1c = c[1] - p.stab_kp * pr - p.stab_kphi * ph;
  const double th1s = c[2] + p.stab_kq * qr + p.stab_ktheta * th;
  const double thtr = c[3] + p.stab_kr * rr;

  // Main rotor thrust, normal to the tip-path plane.
  const double R = p.radius_m, tip = p.omega_rad_s * R, area = kPi * R * R;
  const double k = p.blades * p.air_density * p.lift_slope * p.chord_m * p.omega_rad_s * R * R / 4.0;
  const double mux = ua / tip, muy = va / tip, mu2 = mux * mux + muy * muy;
  const double w_n = wa - b1c * ua - b1s * va;  // velocity along the disc normal, down positive
  double T, vi;
  rotor_thrust(k, tip, th0, w_n, ua * ua + va * va, area, p.air_density, mu2, &T, &vi);
  const double lam = (vi - w_n) / tip;  // inflow through the disc, down positive

  // First-order tip-path-plane flapping: each angle relaxes with tau = 16 / (gamma Omega)
  // towards its quasi-steady value: the cyclic (through the stabiliser), the lag behind the
  // body rates, blow-back away from the airspeed and, for coning in forward flight, a tilt
  // towards the advancing (right) side.
  const double tau = 16.0 / (p.lock_number * p.omega_rad_s);
  const double blow = 2.0 * ((4.0 / 3.0) * th0 + lam) / (1.0 - 0.5 * mu2);
  const double b0_ss = (p.lock_number / 8.0) * (th0 * (1.0 + mu2) - (4.0 / 3.0) * lam);
  const double b1c_ss = th1s + tau * qr - blow * mux;
  const double b1s_ss = th1c - tau * pr - blow * muy + (4.0 / 3.0) * mux * b0 / (1.0 + 0.5 * mu2);

  const double sb1c = std::sin(b1c), sb1s = std::sin(b1s);
  const double xm = T * sb1c, ym = T * sb1s, zm = -T * std::cos(b1c) * std::cos(b1s);
  const double lm = p.hub_height_m * ym + p.hub_stiffness * b1s;
  const double mm = -p.hub_height_m * xm - p.hub_stiffness * b1c;
  // Torque: induced and climb power plus profile power, over Omega. Reacts nose right.
  const double sigma = p.blades * p.chord_m / (kPi * R);
  const double p0 = p.air_density * area * tip * tip * tip * sigma * p.profile_drag / 8.0 * (1.0 + 4.6 * mu2);
  const double power = T * (p.induced_factor * vi - w_n) + p0;
  const double nm = power / p.omega_rad_s;

  // Tail rotor: thrust to the right at the end of the boom.
  const double tR = p.tr_radius_m, ttip = p.tr_omega_rad_s * tR, tarea = kPi * tR * tR;
  const double kt = p.tr_blades * p.air_density * p.lift_slope * p.tr_chord_m * p.tr_omega_rad_s * tR * tR / 4.0;
  const double v_tail = va - rr * p.tr_arm_m + pr * p.tr_height_m;
  const double w_tail = wa + qr * p.tr_arm_m;
  const double tedge2 = ua * ua + w_tail * w_tail;
  double Tt, vit;
  rotor_thrust(kt, ttip, thtr, -v_tail, tedge2, tarea, p.air_density, tedge2 / (ttip * ttip), &Tt, &vit);

  // Fuselage drag, in the main rotor's downwash.
  const double fz = wa - vi;
  const double vf = std::sqrt(ua * ua + va * va + fz * fz);
  const double hq = 0.5 * p.air_density * vf;
  const double xf = -hq * p.area_x * ua, yf = -hq * p.area_y * va, zf = -hq * p.area_z * fz;

  const double mg = p.mass_kg * p.gravity;
  const double X = xm + xf - mg * sth;
  const double Y = ym + Tt + yf + mg * sph * cth;
  const double Z = zm + zf + mg * cph * cth;
  const double L = lm + p.tr_height_m * Tt;
  const double M = mm;
  const double N = nm - p.tr_arm_m * Tt;

  State& d = *ds;
  d[0] = rr * v - qr * w + X / p.mass_kg;
  d[1] = pr * w - rr * u + Y / p.mass_kg;
  d[2] = qr * u - pr * v + Z / p.mass_kg;
  d[3] = ((p.iyy - p.izz) * qr * rr + L) / p.ixx;
  d[4] = ((p.izz - p.ixx) * pr * rr + M) / p.iyy;
  d[5] = ((p.ixx - p.iyy) * pr * qr + N) / p.izz;
  d[6] = (qr * sph + rr * cph) / cth;
  d[7] = qr * cph - rr * sph;
  d[8] = pr + (qr * sph + rr * cph) * sth / cth;
  d[9] = (b0_ss - b0) / tau;
  d[10] = (b1c_ss - b1c) / tau;
  d[11] = (b1s_ss - b1s) / tau;
  d[12] = r00 * u + r01 * v + r02 * w;
  d[13] = r10 * u + r11 * v + r12 * w;
  d[14] = r20 * u + r21 * v + r22 * w;
  if (rotor) *rotor = {T, vi, nm, power, Tt, vit};
}

void rk4_step(const Params& p, State* s, const Controls& c, const Vec3& wind, double dt) {
  State k1, k2, k3, k4, t;
  derivatives(p, *s, c, wind, &k1);
  for (int i = 0; i < NS; ++i) t[i] = (*s)[i] + 0.5 * dt * k1[i];
  derivatives(p, t, c, wind, &k2);
  for (int i = 0; i < NS; ++i) t[i] = (*s)[i] + 0.5 * dt * k2[i];
  derivatives(p, t, c, wind, &k3);
  for (int i = 0; i < NS; ++i) t[i] = (*s)[i] + dt * k3[i];
  derivatives(p, t, c, wind, &k4);
  for (int i = 0; i < NS; ++i) (*s)[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

namespace {

void linear_rate(const Linear& m, const double* s, const double* du, double* out) {
  double rb[NL] = {};
  if (m.aero_only) rigid_body_rates(m.gravity, m.ixx, m.iyy, m.izz, s, rb);
  const double* a = m.aero_only ? m.a_aero.data() : m.a.data();
  for (int i = 0; i < NL; ++i) {
    double acc = m.bias[i] + (m.aero_only ? rb[i] + m.f0[i] : 0.0);
    for (int j = 0; j < NL; ++j) acc += a[i * NL + j] * (s[j] - m.s_trim[j]);
    for (int j = 0; j < NU; ++j) acc += m.b[i * NU + j] * du[j];
    out[i] = acc;
  }
}

}  // namespace

void rigid_body_rates(double g, double ixx, double iyy, double izz, const double* s, double* d) {
  const double u = s[0], v = s[1], w = s[2], p = s[3], q = s[4], r = s[5], th = s[7], ph = s[8];
  const double cth = std::cos(th), sth = std::sin(th), cph = std::cos(ph), sph = std::sin(ph);
  d[0] = r * v - q * w - g * sth;
  d[1] = p * w - r * u + g * sph * cth;
  d[2] = q * u - p * v + g * cph * cth;
  d[3] = (iyy - izz) * q * r / ixx;
  d[4] = (izz - ixx) * p * r / iyy;
  d[5] = (ixx - iyy) * p * q / izz;
  d[6] = (q * sph + r * cph) / cth;
  d[7] = q * cph - r * sph;
  d[8] = p + (q * sph + r * cph) * sth / cth;
}

void linear_step(const Linear& m, std::array<double, NL>* s, const Controls& c, double dt) {
  double du[NU];
  for (int j = 0; j < NU; ++j) du[j] = c[j] - m.c_trim[j];
  double k1[NL], k2[NL], k3[NL], k4[NL], t[NL];
  double* x = s->data();
  linear_rate(m, x, du, k1);
  for (int i = 0; i < NL; ++i) t[i] = x[i] + 0.5 * dt * k1[i];
  linear_rate(m, t, du, k2);
  for (int i = 0; i < NL; ++i) t[i] = x[i] + 0.5 * dt * k2[i];
  linear_rate(m, t, du, k3);
  for (int i = 0; i < NL; ++i) t[i] = x[i] + dt * k3[i];
  linear_rate(m, t, du, k4);
  for (int i = 0; i < NL; ++i) x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

std::array<double, 4> outputs(const double* s9) {
  const double u = s9[0], v = s9[1], w = s9[2], psi = s9[6], th = s9[7], ph = s9[8];
  const double cps = std::cos(psi), sps = std::sin(psi), cth = std::cos(th), sth = std::sin(th);
  const double cph = std::cos(ph), sph = std::sin(ph);
  return {cth * cps * u + (sph * sth * cps - cph * sps) * v + (cph * sth * cps + sph * sps) * w,
          cth * sps * u + (sph * sth * sps + cph * cps) * v + (cph * sth * sps - sph * cps) * w,
          -sth * u + sph * cth * v + cph * cth * w, psi};
}

namespace {

// The outputs at the end of one step with controls c held.
std::array<double, 4> fly_step(const Params& p, const Linear* lin, const State& s0, const Controls& c,
                               const Vec3& wind, const IsSettings& is) {
  const double dt = is.step_s / is.substeps;
  if (lin) {
    std::array<double, NL> x;
    std::copy(s0.begin(), s0.begin() + NL, x.begin());
    for (int i = 0; i < is.substeps; ++i) linear_step(*lin, &x, c, dt);
    return outputs(x.data());
  }
  State x = s0;
  for (int i = 0; i < is.substeps; ++i) rk4_step(p, &x, c, wind, dt);
  return outputs(x.data());
}

}  // namespace

IsResult inverse_step(const Params& p, const Linear* linear, const State& s, const Controls& c_prev,
                      const std::array<double, 4>& target, const Vec3& wind, const IsSettings& is) {
  IsResult res;
  Controls c;
  for (int j = 0; j < NU; ++j) c[j] = std::clamp(c_prev[j], is.c_min[j], is.c_max[j]);
  auto residual = [&](const std::array<double, 4>& h) {
    std::array<double, 4> r;
    for (int i = 0; i < 4; ++i) r[i] = target[i] - h[i];
    r[3] = wrap(r[3]);
    return r;
  };
  std::array<double, 4> r = residual(fly_step(p, linear, s, c, wind, is));
  // The Jacobian is computed once and kept while the steps keep shrinking (a chord method:
  // over one step the outputs are nearly linear in the controls); it is computed again when a
  // step is not at most 0.3 of the one before, or a control met its limit.
  double J[4][NU];
  bool recompute = true;
  double last_move = 1e300;
  for (int it = 0; it < is.max_iterations; ++it) {
    res.iterations = it + 1;
    if (recompute) {
      // Finite differences, stepping inwards at a limit.
      for (int j = 0; j < NU; ++j) {
        Controls cj = c;
        const double h = (c[j] + is.fd_step > is.c_max[j]) ? -is.fd_step : is.fd_step;
        cj[j] += h;
        const auto rj = residual(fly_step(p, linear, s, cj, wind, is));
        for (int i = 0; i < 4; ++i) J[i][j] = (r[i] - rj[i]) / h;  // d(output)/d(control)
      }
    }
    // Weighted Gauss-Newton step: min |W (r - J dc)|^2 + sum wu (c + dc - c_prev)^2, with
    // controls that would leave their limits fixed at them and the rest solved again.
    std::array<bool, NU> fixed{};
    bool any_clipped = false;
    Controls dc{};
    for (int pass = 0; pass <= NU; ++pass) {
      int idx[NU], n = 0;
      for (int j = 0; j < NU; ++j)
        if (!fixed[j]) idx[n++] = j;
      double m[NU * NU] = {}, rhs[NU] = {};
      for (int a = 0; a < n; ++a) {
        const int ja = idx[a];
        double g = 0.0;
        for (int i = 0; i < 4; ++i) {
          double ri = r[i];
          for (int j = 0; j < NU; ++j)
            if (fixed[j]) ri -= J[i][j] * dc[j];
          g += is.weights_h[i] * is.weights_h[i] * J[i][ja] * ri;
        }
        rhs[a] = g - is.weights_u[ja] * (c[ja] - c_prev[ja]);
        for (int b = 0; b < n; ++b) {
          const int jb = idx[b];
          double acc = 0.0;
          for (int i = 0; i < 4; ++i) acc += is.weights_h[i] * is.weights_h[i] * J[i][ja] * J[i][jb];
          m[a * n + b] = acc + (a == b ? is.weights_u[ja] + 1e-12 : 0.0);
        }
      }
      if (n > 0 && !solve(n, m, rhs)) break;
      for (int a = 0; a < n; ++a) dc[idx[a]] = rhs[a];
      bool clipped = false;
      for (int j = 0; j < NU; ++j) {
        if (fixed[j]) continue;
        if (c[j] + dc[j] > is.c_max[j]) { dc[j] = is.c_max[j] - c[j]; fixed[j] = clipped = true; }
        else if (c[j] + dc[j] < is.c_min[j]) { dc[j] = is.c_min[j] - c[j]; fixed[j] = clipped = true; }
      }
      any_clipped = any_clipped || clipped;
      if (!clipped) break;
    }
    double move = 0.0;
    for (int j = 0; j < NU; ++j) {
      c[j] += dc[j];
      move = std::max(move, std::fabs(dc[j]));
    }
    recompute = any_clipped || move > 0.3 * last_move;
    last_move = move;
    r = residual(fly_step(p, linear, s, c, wind, is));
    double err = 0.0;
    for (int i = 0; i < 4; ++i) err = std::max(err, std::fabs(is.weights_h[i] * r[i]));
    if (err < is.tolerance || move < 1e-3 * is.fd_step) {  // met, or stationary (smoothing on)
      res.converged = true;
      break;
    }
  }
  res.controls = c;
  res.residual = r;
  for (int j = 0; j < NU; ++j) res.saturated[j] = c[j] <= is.c_min[j] || c[j] >= is.c_max[j];
  return res;
}

}  // namespace rotornav::heli
