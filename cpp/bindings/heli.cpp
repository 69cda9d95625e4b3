// Python bindings of the helicopter: parameters, model, linear model, inverse simulation step.
#include "common.hpp"
#include "rotornav/heli.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_heli(nb::module_& m) {
  using namespace rotornav::heli;
  nb::class_<Params>(m, "HeliParams")
      .def(nb::init<>())
      .def_rw("mass_kg", &Params::mass_kg)
      .def_rw("gravity", &Params::gravity)
      .def_rw("air_density", &Params::air_density)
      .def_rw("radius_m", &Params::radius_m)
      .def_rw("omega_rad_s", &Params::omega_rad_s)
      .def_rw("blades", &Params::blades)
      .def_rw("chord_m", &Params::chord_m)
      .def_rw("lift_slope", &Params::lift_slope)
      .def_rw("profile_drag", &Params::profile_drag)
      .def_rw("induced_factor", &Params::induced_factor)
      .def_rw("lock_number", &Params::lock_number)
      .def_rw("hub_stiffness", &Params::hub_stiffness)
      .def_rw("hub_height_m", &Params::hub_height_m)
      .def_rw("ixx", &Params::ixx)
      .def_rw("iyy", &Params::iyy)
      .def_rw("izz", &Params::izz)
      .def_rw("area_x", &Params::area_x)
      .def_rw("area_y", &Params::area_y)
      .def_rw("area_z", &Params::area_z)
      .def_rw("tr_radius_m", &Params::tr_radius_m)
      .def_rw("tr_omega_rad_s", &Params::tr_omega_rad_s)
      .def_rw("tr_blades", &Params::tr_blades)
      .def_rw("tr_chord_m", &Params::tr_chord_m)
      .def_rw("tr_arm_m", &Params::tr_arm_m)
      .def_rw("tr_height_m", &Params::tr_height_m)
      .def_rw("stab_kp", &Params::stab_kp)
      .def_rw("stab_kq", &Params::stab_kq)
      .def_rw("stab_kr", &Params::stab_kr)
      .def_rw("stab_kphi", &Params::stab_kphi)
      .def_rw("stab_ktheta", &Params::stab_ktheta)
      ;

  m.def("heli_derivatives",
        [](const Params& p, In<double, nb::ndim<1>> state, In<double, nb::ndim<1>> controls,
           In<double, nb::ndim<1>> wind) {
          State ds;
          Rotor rotor;
          derivatives(p, to_array<NS>(state, "state"), to_array<NU>(controls, "controls"), to_array<3>(wind, "wind"),
                      &ds, &rotor);
          nb::dict aux;
          aux["thrust_n"] = rotor.thrust_n;
          aux["induced_mps"] = rotor.induced_mps;
          aux["torque_nm"] = rotor.torque_nm;
          aux["power_w"] = rotor.power_w;
          aux["tr_thrust_n"] = rotor.tr_thrust_n;
          aux["tr_induced_mps"] = rotor.tr_induced_mps;
          return nb::make_tuple(from_array(ds), aux);
        },
        "params"_a, "state"_a, "controls"_a, "wind"_a);

  m.def("heli_simulate",
        [](const Params& p, In<double, nb::ndim<1>> state, In<double, nb::ndim<2>> controls,
           In<double, nb::ndim<2>> wind, double dt, int substeps) {
          const std::size_t n = controls.shape(0);
          if (controls.shape(1) != NU) throw std::invalid_argument("controls must be an (n, 4) array");
          if (wind.shape(0) != n || wind.shape(1) != 3) throw std::invalid_argument("wind must be an (n, 3) array");
          if (substeps < 1 || !(dt > 0)) throw std::invalid_argument("dt must be > 0 and substeps >= 1");
          State s = to_array<NS>(state, "state");
          double* out;
          auto arr = owned<double>(n + 1, NS, &out, true);
          {
            nb::gil_scoped_release release;
            std::copy(s.begin(), s.end(), out);
            const double* c = controls.data();
            const double* w = wind.data();
            for (std::size_t k = 0; k < n; ++k) {
              const Controls ck{c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]};
              const Vec3 wk{w[3 * k], w[3 * k + 1], w[3 * k + 2]};
              for (int i = 0; i < substeps; ++i) rk4_step(p, &s, ck, wk, dt / substeps);
              std::copy(s.begin(), s.end(), out + (k + 1) * NS);
            }
          }
          return arr;
        },
        "params"_a, "state"_a, "controls"_a, "wind"_a, "dt"_a, "substeps"_a);

  nb::class_<Linear>(m, "HeliLinear")
      .def("__init__",
           [](Linear* self, In<double, nb::ndim<2>> a, In<double, nb::ndim<2>> b, In<double, nb::ndim<1>> s_trim,
              In<double, nb::ndim<1>> c_trim) {
             if (a.shape(0) != NL || a.shape(1) != NL) throw std::invalid_argument("A must be 9 x 9");
             if (b.shape(0) != NL || b.shape(1) != NU) throw std::invalid_argument("B must be 9 x 4");
             new (self) Linear();
             std::copy(a.data(), a.data() + NL * NL, self->a.begin());
             std::copy(b.data(), b.data() + NL * NU, self->b.begin());
             self->s_trim = to_array<NL>(s_trim, "s_trim");
             self->c_trim = to_array<NU>(c_trim, "c_trim");
           },
           "a"_a, "b"_a, "s_trim"_a, "c_trim"_a)
      .def("set_bias", [](Linear& l, In<double, nb::ndim<1>> v) { l.bias = to_array<NL>(v, "bias"); }, "bias"_a)
      .def("set_aero_only",
           [](Linear& l, In<double, nb::ndim<2>> a_aero, In<double, nb::ndim<1>> f0, double gravity, double ixx,
              double iyy, double izz) {
             if (a_aero.shape(0) != NL || a_aero.shape(1) != NL) throw std::invalid_argument("a_aero must be 9 x 9");
             std::copy(a_aero.data(), a_aero.data() + NL * NL, l.a_aero.begin());
             l.f0 = to_array<NL>(f0, "f0");
             l.gravity = gravity;
             l.ixx = ixx;
             l.iyy = iyy;
             l.izz = izz;
             l.aero_only = true;
           },
           "a_aero"_a, "f0"_a, "gravity"_a, "ixx"_a, "iyy"_a, "izz"_a)
      .def("simulate",
           [](const Linear& lin, In<double, nb::ndim<1>> state, In<double, nb::ndim<2>> controls, double dt,
              int substeps) {
             const std::size_t n = controls.shape(0);
             if (controls.shape(1) != NU) throw std::invalid_argument("controls must be an (n, 4) array");
             std::array<double, NL> s = to_array<NL>(state, "state");
             double* out;
             auto arr = owned<double>(n + 1, NL, &out, true);
             std::copy(s.begin(), s.end(), out);
             const double* c = controls.data();
             for (std::size_t k = 0; k < n; ++k) {
               const Controls ck{c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]};
               for (int i = 0; i < substeps; ++i) linear_step(lin, &s, ck, dt / substeps);
               std::copy(s.begin(), s.end(), out + (k + 1) * NL);
             }
             return arr;
           },
           "state"_a, "controls"_a, "dt"_a, "substeps"_a);

  m.def("heli_rigid_body_rates",
        [](double gravity, double ixx, double iyy, double izz, In<double, nb::ndim<1>> s9) {
          const auto s = to_array<NL>(s9, "state");
          std::array<double, NL> out;
          rigid_body_rates(gravity, ixx, iyy, izz, s.data(), out.data());
          return from_array(out);
        },
        "gravity"_a, "ixx"_a, "iyy"_a, "izz"_a, "state"_a);

  nb::class_<IsSettings>(m, "IsSettings")
      .def(nb::init<>())
      .def_rw("step_s", &IsSettings::step_s)
      .def_rw("substeps", &IsSettings::substeps)
      .def_rw("max_iterations", &IsSettings::max_iterations)
      .def_rw("tolerance", &IsSettings::tolerance)
      .def_rw("fd_step", &IsSettings::fd_step)
      .def("set_vectors",
           [](IsSettings& s, In<double, nb::ndim<1>> weights_u, In<double, nb::ndim<1>> weights_h,
              In<double, nb::ndim<1>> c_min, In<double, nb::ndim<1>> c_max) {
             s.weights_u = to_array<NU>(weights_u, "weights_u");
             s.weights_h = to_array<4>(weights_h, "weights_h");
             s.c_min = to_array<NU>(c_min, "c_min");
             s.c_max = to_array<NU>(c_max, "c_max");
           },
           "weights_u"_a, "weights_h"_a, "c_min"_a, "c_max"_a);

  m.def("inverse_step",
        [](const Params& p, const Linear* linear, In<double, nb::ndim<1>> state, In<double, nb::ndim<1>> c_prev,
           In<double, nb::ndim<1>> target, In<double, nb::ndim<1>> wind, const IsSettings& is) {
          const State s = to_array<NS>(state, "state");
          const Controls c = to_array<NU>(c_prev, "c_prev");
          const auto t = to_array<4>(target, "target");
          const Vec3 w = to_array<3>(wind, "wind");
          IsResult r;
          {
            nb::gil_scoped_release release;
            r = inverse_step(p, linear, s, c, t, w, is);
          }
          return nb::make_tuple(from_array(r.controls), from_array(r.residual), r.iterations, r.converged,
                                nb::make_tuple(r.saturated[0], r.saturated[1], r.saturated[2], r.saturated[3]));
        },
        "params"_a, "linear"_a.none(), "state"_a, "c_prev"_a, "target"_a, "wind"_a, "settings"_a);
}

}  // namespace rotornav::bindings
