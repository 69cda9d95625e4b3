// Python bindings of the potential field and the clearance check of a segment.
#include "common.hpp"
#include "rotornav/field.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_field(nb::module_& m) {
  nb::class_<FieldSettings>(m, "FieldSettings")
      .def(nb::init<>())
      .def_rw("goal_intensity", &FieldSettings::goal_intensity)
      .def_rw("obstacle_intensity", &FieldSettings::obstacle_intensity)
      .def_rw("radius_m", &FieldSettings::radius_m)
      .def_rw("half_angle_rad", &FieldSettings::half_angle_rad)
      .def_rw("hit_cap", &FieldSettings::hit_cap)
      .def_rw("threshold", &FieldSettings::threshold)
      .def_rw("mass_kg", &FieldSettings::mass_kg)
      .def_rw("max_speed_mps", &FieldSettings::max_speed_mps)
      .def_rw("min_turn_radius_m", &FieldSettings::min_turn_radius_m)
      .def_rw("dt_s", &FieldSettings::dt_s)
      .def_rw("goal_tolerance_m", &FieldSettings::goal_tolerance_m)
      .def_rw("max_steps", &FieldSettings::max_steps)
      ;

  m.def("field_force",
        [](const HitGrid& g, double x, double y, double psi, double gx, double gy, const FieldSettings& s) {
          double fx, fy;
          {
            nb::gil_scoped_release release;
            field_force(g, x, y, psi, gx, gy, s, &fx, &fy);
          }
          return nb::make_tuple(fx, fy);
        },
        "grid"_a, "x"_a, "y"_a, "psi"_a, "gx"_a, "gy"_a, "settings"_a);

  m.def("field_path",
        [](const HitGrid& g, double x, double y, double psi, double v0, double gx, double gy, const FieldSettings& s) {
          FieldPath p;
          {
            nb::gil_scoped_release release;
            p = field_path(g, x, y, psi, v0, gx, gy, s);
          }
          const std::size_t n = p.xs.size();
          double* out;
          auto arr = owned<double>(n, 4, &out, true);
          for (std::size_t i = 0; i < n; ++i) {
            out[4 * i] = p.xs[i];
            out[4 * i + 1] = p.ys[i];
            out[4 * i + 2] = p.psis[i];
            out[4 * i + 3] = p.speeds[i];
          }
          return nb::make_tuple(arr, p.reached);
        },
        "grid"_a, "x"_a, "y"_a, "psi"_a, "v0"_a, "gx"_a, "gy"_a, "settings"_a);

  m.def("segment_clear", &segment_clear, "grid"_a, "x0"_a, "y0"_a, "x1"_a, "y1"_a, "radius_m"_a, "threshold"_a,
        nb::call_guard<nb::gil_scoped_release>());
}

}  // namespace rotornav::bindings
