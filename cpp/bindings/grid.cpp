// Python bindings of the hit-count grid and its straight-surface evidence.
#include "common.hpp"
#include "rotornav/grid.hpp"
#include "rotornav/surface.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_grid(nb::module_& m) {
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
}

}  // namespace rotornav::bindings
