// Python bindings of the compiled core, exposed as rotornav._core. The Python wrappers
// validate inputs and own the documentation; these functions trust their arguments'
// shapes only after the checks below.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "astar.hpp"
#include "field.hpp"
#include "grid.hpp"
#include "heli.hpp"
#include "match.hpp"
#include "raycast.hpp"
#include "surface.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace rotornav;

namespace {

template <class T, class... Dims>
using In = nb::ndarray<const T, nb::c_contig, nb::device::cpu, Dims...>;
template <class T>
using Out = nb::ndarray<nb::numpy, T>;

// A fresh numpy array that owns its buffer.
template <class T>
Out<T> owned(std::size_t rows, std::size_t cols, T** data, bool two_d) {
  *data = new T[rows * cols]();
  nb::capsule owner(*data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  if (two_d) return Out<T>(*data, {rows, cols}, owner);
  return Out<T>(*data, {rows * cols}, owner);
}

std::vector<Segment> to_segments(const In<double, nb::ndim<2>>& a) {
  if (a.shape(1) != 4) throw std::invalid_argument("segments must be an (n, 4) array of x0, y0, x1, y1");
  std::vector<Segment> s(a.shape(0));
  const double* p = a.data();
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = {p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]};
  return s;
}

template <std::size_t N>
std::array<double, N> to_array(const In<double, nb::ndim<1>>& a, const char* what) {
  if (a.shape(0) != N) throw std::invalid_argument(std::string(what) + " must have " + std::to_string(N) + " values");
  std::array<double, N> out;
  std::copy(a.data(), a.data() + N, out.begin());
  return out;
}

template <std::size_t N>
Out<double> from_array(const std::array<double, N>& a) {
  double* out;
  auto arr = owned<double>(1, N, &out, false);
  std::copy(a.begin(), a.end(), out);
  return arr;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "rotornav's compiled core: ray casting, the hit-count grid, grid searches, the helicopter.";

  nb::class_<SegmentIndex>(m, "SegmentIndex")
      .def("__init__",
           [](SegmentIndex* self, In<double, nb::ndim<2>> segments, double cell_m) {
             new (self) SegmentIndex(to_segments(segments), cell_m);
           },
           "segments"_a, "cell_m"_a = 0.0)
      .def("cast",
           [](const SegmentIndex& s, double x, double y, In<double, nb::ndim<1>> angles, double max_range) {
             double* out;
             auto arr = owned<double>(1, angles.shape(0), &out, false);
             {
               nb::gil_scoped_release release;
               s.cast_many(x, y, angles.data(), angles.shape(0), max_range, out);
             }
             return arr;
           },
           "x"_a, "y"_a, "angles"_a, "max_range"_a)
      .def("nearest_distance",
           [](const SegmentIndex& s, In<double, nb::ndim<1>> xs, In<double, nb::ndim<1>> ys, double limit) {
             if (xs.shape(0) != ys.shape(0)) throw std::invalid_argument("xs and ys differ in length");
             double* out;
             auto arr = owned<double>(1, xs.shape(0), &out, false);
             {
               nb::gil_scoped_release release;
               for (std::size_t i = 0; i < xs.shape(0); ++i) out[i] = s.nearest_distance(xs.data()[i], ys.data()[i], limit);
             }
             return arr;
           },
           "xs"_a, "ys"_a, "limit"_a)
      .def("disc_free",
           [](const SegmentIndex& s, In<double, nb::ndim<1>> xs, In<double, nb::ndim<1>> ys, double radius) {
             if (xs.shape(0) != ys.shape(0)) throw std::invalid_argument("xs and ys differ in length");
             bool* out;
             auto arr = owned<bool>(1, xs.shape(0), &out, false);
             {
               nb::gil_scoped_release release;
               for (std::size_t i = 0; i < xs.shape(0); ++i) out[i] = s.disc_free(xs.data()[i], ys.data()[i], radius);
             }
             return arr;
           },
           "xs"_a, "ys"_a, "radius"_a)
      .def_prop_ro("cell_m", &SegmentIndex::cell_m)
      .def_prop_ro("bounds", [](const SegmentIndex& s) {
        return nb::make_tuple(s.min_x(), s.min_y(), s.max_x(), s.max_y());
      });

  m.def("rasterize_segments",
        [](In<double, nb::ndim<2>> segments, double x0, double y0, double res, int rows, int cols) {
          if (rows <= 0 || cols <= 0) throw std::invalid_argument("raster must have positive rows and cols");
          const auto segs = to_segments(segments);
          std::uint8_t* out;
          auto arr = owned<std::uint8_t>(rows, cols, &out, true);
          {
            nb::gil_scoped_release release;
            rasterize_segments(segs, x0, y0, res, rows, cols, out);
          }
          return arr;
        },
        "segments"_a, "x0"_a, "y0"_a, "res"_a, "rows"_a, "cols"_a);

  nb::class_<SurfaceMap>(m, "SurfaceMap")
      .def(nb::init<double, double, double, double, bool>(), "block_m"_a, "noise_m"_a, "noise_rel"_a, "window_m"_a,
           "sided"_a = false)
      .def("integrate",
           [](SurfaceMap& g, double x, double y, double psi, double angle_min, double increment,
              In<double, nb::ndim<1>> ranges, double range_min, double range_max) {
             nb::gil_scoped_release release;
             g.integrate(x, y, psi, angle_min, increment, ranges.data(), ranges.shape(0), range_min, range_max);
           },
           "x"_a, "y"_a, "psi"_a, "angle_min"_a, "increment"_a, "ranges"_a, "range_min"_a, "range_max"_a)
      .def("fit",
           [](const SurfaceMap& g, double qx, double qy, double radius_m) {
             const SurfaceFit f = g.fit(qx, qy, radius_m);
             return nb::make_tuple(f.mx, f.my, f.nx, f.ny, f.hits, f.ratio);
           },
           "qx"_a, "qy"_a, "radius_m"_a)
      .def("refine_heading",
           [](const SurfaceMap& g, double x, double y, double psi, double angle_min, double increment,
              In<double, nb::ndim<1>> ranges, double range_min, double range_max, double sigma_m, double sigma_rel,
              double surface_sigma_m, double gate, int steps, double radius_min_m, double radius_sigmas,
              double max_ratio, double min_hits, int min_points) {
             HeadingRefinement h;
             {
               nb::gil_scoped_release release;
               h = g.refine_heading(x, y, psi, angle_min, increment, ranges.data(), ranges.shape(0), range_min, range_max,
                                    sigma_m, sigma_rel, surface_sigma_m, gate, steps, radius_min_m, radius_sigmas,
                                    max_ratio, min_hits, min_points);
             }
             return nb::make_tuple(h.psi, h.points);
           },
           "x"_a, "y"_a, "psi"_a, "angle_min"_a, "increment"_a, "ranges"_a, "range_min"_a, "range_max"_a,
           "sigma_m"_a, "sigma_rel"_a, "surface_sigma_m"_a, "gate"_a, "steps"_a, "radius_min_m"_a,
           "radius_sigmas"_a, "max_ratio"_a, "min_hits"_a, "min_points"_a);

  nb::class_<HitGrid>(m, "HitGrid")
      .def(nb::init<double>(), "cell_m"_a)
      .def_prop_ro("cell_m", &HitGrid::cell_m)
      .def_prop_ro("empty", &HitGrid::empty)
      .def_prop_ro("cell_bounds", [](const HitGrid& g) {
        return nb::make_tuple(g.min_ix(), g.min_iy(), g.max_ix(), g.max_iy());
      })
      .def_prop_ro("allocated_tiles", &HitGrid::allocated_tiles)
      .def_prop_ro("hits_added", &HitGrid::hits_added)
      .def("count", &HitGrid::count, "ix"_a, "iy"_a)
      .def("add_hits", &HitGrid::add_hits, "ix"_a, "iy"_a, "n"_a)
      .def("set_free_space", &HitGrid::set_free_space, "free_ratio"_a, "margin_m"_a, "margin_rel"_a, "min_incidence_rad"_a)
      .def("set_join", &HitGrid::set_join, "points"_a, "max_step_rel"_a, "max_step_m"_a)
      .def("set_sides", &HitGrid::set_sides, "noise_m"_a, "noise_rel"_a, "window_m"_a)
      .def("facing_count", &HitGrid::facing_count, "ix"_a, "iy"_a, "dx"_a, "dy"_a)
      .def("integrate",
           [](HitGrid& g, double x, double y, double psi, double angle_min, double increment,
              In<double, nb::ndim<1>> ranges, double range_min, double range_max) {
             nb::gil_scoped_release release;
             return g.integrate(x, y, psi, angle_min, increment, ranges.data(), ranges.shape(0), range_min, range_max);
           },
           "x"_a, "y"_a, "psi"_a, "angle_min"_a, "increment"_a, "ranges"_a, "range_min"_a, "range_max"_a)
      .def("virtual_scan",
           [](const HitGrid& g, double x, double y, In<double, nb::ndim<1>> angles, double max_range,
              std::uint16_t threshold, double window_m, double window_rel, int recentre) {
             double* out;
             auto arr = owned<double>(1, angles.shape(0), &out, false);
             {
               nb::gil_scoped_release release;
               g.virtual_scan(x, y, angles.data(), angles.shape(0), max_range, threshold, out, window_m, window_rel, recentre);
             }
             return arr;
           },
           "x"_a, "y"_a, "angles"_a, "max_range"_a, "threshold"_a, "window_m"_a = 0.0, "window_rel"_a = 0.0,
           "recentre"_a = 0)
      .def("copy", [](const HitGrid& g) { return HitGrid(g); })
      .def("window",
           [](const HitGrid& g, std::int64_t ix0, std::int64_t iy0, int nx, int ny, int factor) {
             if (nx <= 0 || ny <= 0) throw std::invalid_argument("window must have positive size");
             std::uint16_t* out;
             auto arr = owned<std::uint16_t>(ny, nx, &out, true);
             {
               nb::gil_scoped_release release;
               g.window(ix0, iy0, nx, ny, out, factor);
             }
             return arr;
           },
           "ix0"_a, "iy0"_a, "nx"_a, "ny"_a, "factor"_a = 1)
      .def("coarsen",
           [](const HitGrid& g, int factor, std::uint16_t threshold, std::int64_t cx0, std::int64_t cy0, int cnx, int cny,
              std::uint32_t min_hits, bool free_space) {
             if (cnx <= 0 || cny <= 0) throw std::invalid_argument("coarse window must have positive size");
             std::uint8_t* out;
             auto arr = owned<std::uint8_t>(cny, cnx, &out, true);
             {
               nb::gil_scoped_release release;
               g.coarsen(factor, threshold, cx0, cy0, cnx, cny, out, min_hits, free_space);
             }
             return arr;
           },
           "factor"_a, "threshold"_a, "cx0"_a, "cy0"_a, "cnx"_a, "cny"_a, "min_hits"_a = 1, "free_space"_a = false);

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

  m.def("astar",
        [](In<std::uint8_t, nb::ndim<2>> blocked, int r0, int c0, int r1, int c1, int heuristic, bool jump) {
          const int rows = static_cast<int>(blocked.shape(0)), cols = static_cast<int>(blocked.shape(1));
          AStarResult r;
          {
            nb::gil_scoped_release release;
            r = astar(blocked.data(), rows, cols, r0, c0, r1, c1, heuristic, jump);
          }
          const std::size_t k = r.path.size() / 2;
          std::int32_t* out;
          auto arr = owned<std::int32_t>(k, 2, &out, true);
          std::copy(r.path.begin(), r.path.end(), out);
          return nb::make_tuple(r.found, r.length, arr, r.expanded);
        },
        "blocked"_a, "r0"_a, "c0"_a, "r1"_a, "c1"_a, "heuristic"_a, "jump"_a = false);

  m.def("bfs_steps",
        [](In<std::uint8_t, nb::ndim<2>> blocked, int r0, int c0, bool eight) {
          const int rows = static_cast<int>(blocked.shape(0)), cols = static_cast<int>(blocked.shape(1));
          std::int32_t* out;
          auto arr = owned<std::int32_t>(rows, cols, &out, true);
          {
            nb::gil_scoped_release release;
            bfs_steps(blocked.data(), rows, cols, r0, c0, eight, out);
          }
          return arr;
        },
        "blocked"_a, "r0"_a, "c0"_a, "eight"_a);

  m.def("label_regions",
        [](In<std::uint8_t, nb::ndim<2>> blocked) {
          const int rows = static_cast<int>(blocked.shape(0)), cols = static_cast<int>(blocked.shape(1));
          std::int32_t* out;
          auto arr = owned<std::int32_t>(rows, cols, &out, true);
          int count;
          {
            nb::gil_scoped_release release;
            count = label_regions(blocked.data(), rows, cols, out);
          }
          return nb::make_tuple(arr, count);
        },
        "blocked"_a);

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
