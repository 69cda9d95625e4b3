// Python bindings of the scan matcher: its settings, result, likelihood field, match_scan.
#include "common.hpp"
#include "rotornav/match.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_match(nb::module_& m) {
  nb::class_<MatchSettings>(m, "MatchSettings")
      .def(nb::init<>())
      .def_rw("step_xy_m", &MatchSettings::step_xy_m)
      .def_rw("step_psi_rad", &MatchSettings::step_psi_rad)
      .def_rw("max_step_xy_m", &MatchSettings::max_step_xy_m)
      .def_rw("max_step_psi_rad", &MatchSettings::max_step_psi_rad)
      .def_rw("tol_xy_m", &MatchSettings::tol_xy_m)
      .def_rw("tol_psi_rad", &MatchSettings::tol_psi_rad)
      .def_rw("grow", &MatchSettings::grow)
      .def_rw("shrink", &MatchSettings::shrink)
      .def_rw("max_evaluations", &MatchSettings::max_evaluations)
      .def_rw("sigma_m", &MatchSettings::sigma_m)
      .def_rw("sigma_rel", &MatchSettings::sigma_rel)
      .def_rw("gate", &MatchSettings::gate)
      .def_rw("jump_m", &MatchSettings::jump_m)
      .def_rw("norm", &MatchSettings::norm)
      .def_rw("first_stride", &MatchSettings::first_stride)
      .def_rw("min_points", &MatchSettings::min_points)
      .def_rw("threshold", &MatchSettings::threshold)
      .def_rw("virtual_window_m", &MatchSettings::virtual_window_m)
      .def_rw("virtual_window_rel", &MatchSettings::virtual_window_rel)
      .def_rw("virtual_recentre", &MatchSettings::virtual_recentre)
      .def_rw("prior_xx", &MatchSettings::prior_xx)
      .def_rw("prior_xy", &MatchSettings::prior_xy)
      .def_rw("prior_yy", &MatchSettings::prior_yy)
      .def_rw("profile_half_m", &MatchSettings::profile_half_m)
      .def_rw("profile_steps", &MatchSettings::profile_steps)
      .def_rw("profile_points", &MatchSettings::profile_points)
      .def_rw("max_range_m", &MatchSettings::max_range_m)
      .def_rw("recasts", &MatchSettings::recasts)
      .def_rw("recast_xy_m", &MatchSettings::recast_xy_m)
      .def_rw("recast_psi_rad", &MatchSettings::recast_psi_rad)
      .def_rw("coarse_xy_m", &MatchSettings::coarse_xy_m)
      .def_rw("coarse_psi_rad", &MatchSettings::coarse_psi_rad)
      .def_rw("coarse_res_psi_rad", &MatchSettings::coarse_res_psi_rad)
      .def_rw("coarse_max_range_m", &MatchSettings::coarse_max_range_m)
      .def_rw("coarse_stride", &MatchSettings::coarse_stride)
      .def_rw("coarse_candidates", &MatchSettings::coarse_candidates)
      .def_rw("coarse_retry_error", &MatchSettings::coarse_retry_error)
      .def_rw("coarse_retry_candidates", &MatchSettings::coarse_retry_candidates)
      .def_rw("coarse_prior_xy", &MatchSettings::coarse_prior_xy)
      .def_rw("coarse_prior_psi", &MatchSettings::coarse_prior_psi)
      .def_rw("refine_radius_xy_m", &MatchSettings::refine_radius_xy_m)
      .def_rw("refine_radius_psi_rad", &MatchSettings::refine_radius_psi_rad)
      .def_rw("coarse_skip_error", &MatchSettings::coarse_skip_error)
      .def_rw("coarse_if_moved_m", &MatchSettings::coarse_if_moved_m)
      ;

  nb::class_<MatchResult>(m, "MatchResult")
      .def_ro("x", &MatchResult::x)
      .def_ro("y", &MatchResult::y)
      .def_ro("psi", &MatchResult::psi)
      .def_ro("error", &MatchResult::error)
      .def_ro("inlier_rms_m", &MatchResult::inlier_rms_m)
      .def_ro("inlier_error", &MatchResult::inlier_error)
      .def_ro("points", &MatchResult::points)
      .def_ro("inliers", &MatchResult::inliers)
      .def_ro("valid_points", &MatchResult::valid_points)
      .def_ro("iterations", &MatchResult::iterations)
      .def_ro("passes", &MatchResult::passes)
      .def_ro("coarse_score", &MatchResult::coarse_score)
      .def_ro("hxx", &MatchResult::hxx)
      .def_ro("hxy", &MatchResult::hxy)
      .def_ro("hyy", &MatchResult::hyy)
      .def_ro("profile_wx", &MatchResult::profile_wx)
      .def_ro("profile_wy", &MatchResult::profile_wy)
      .def_ro("profile_mean_m", &MatchResult::profile_mean_m)
      .def_ro("profile_var_m2", &MatchResult::profile_var_m2)
      ;

  nb::class_<LikelihoodField>(m, "LikelihoodField")
      .def(nb::init<>())
      .def("build", &LikelihoodField::build, "grid"_a, "cx"_a, "cy"_a, "reach_m"_a, "res_m"_a, "threshold"_a, "levels"_a = 0,
           nb::call_guard<nb::gil_scoped_release>())
      .def_prop_ro("empty", &LikelihoodField::empty)
      .def_prop_ro("res_m", &LikelihoodField::res_m)
      .def_prop_ro("center", [](const LikelihoodField& f) { return nb::make_tuple(f.center_x(), f.center_y()); })
      .def_prop_ro("reach_m", &LikelihoodField::reach_m)
      .def("at", &LikelihoodField::at, "i"_a, "j"_a)
      .def_prop_ro("levels", &LikelihoodField::levels)
      .def("pooled", &LikelihoodField::pooled, "level"_a, "i"_a, "j"_a)
      .def("cell", [](const LikelihoodField& f, double x, double y) { return nb::make_tuple(f.col(x), f.row(y)); });

  m.def("match_scan",
        [](const HitGrid& g, const LikelihoodField* field, In<double, nb::ndim<1>> ranges, double angle_min,
           double increment, double range_min, double range_max, double gx, double gy, double gpsi,
           const MatchSettings& s) {
          nb::gil_scoped_release release;
          return match_scan(g, field, ranges.data(), ranges.shape(0), angle_min, increment, range_min, range_max,
                            gx, gy, gpsi, s);
        },
        "grid"_a, "field"_a.none(), "ranges"_a, "angle_min"_a, "increment"_a, "range_min"_a, "range_max"_a, "gx"_a,
        "gy"_a, "gpsi"_a, "settings"_a);
}

}  // namespace rotornav::bindings
