// Python bindings of the compiled core, exposed as rotornav._core. The Python wrappers
// validate inputs and own the documentation; these functions trust their arguments'
// shapes only after the checks below.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "astar.hpp"
#include "grid.hpp"
#include "raycast.hpp"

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

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "rotornav's compiled core: ray casting, the hit-count grid, grid searches.";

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

  nb::class_<HitGrid>(m, "HitGrid")
      .def(nb::init<double>(), "cell_m"_a)
      .def_prop_ro("cell_m", &HitGrid::cell_m)
      .def_prop_ro("empty", &HitGrid::empty)
      .def_prop_ro("cell_bounds", [](const HitGrid& g) {
        return nb::make_tuple(g.min_ix(), g.min_iy(), g.max_ix(), g.max_iy());
      })
      .def_prop_ro("allocated_tiles", &HitGrid::allocated_tiles)
      .def("count", &HitGrid::count, "ix"_a, "iy"_a)
      .def("add_hits", &HitGrid::add_hits, "ix"_a, "iy"_a, "n"_a)
      .def("integrate",
           [](HitGrid& g, double x, double y, double psi, double angle_min, double increment,
              In<double, nb::ndim<1>> ranges, double range_min, double range_max) {
             nb::gil_scoped_release release;
             return g.integrate(x, y, psi, angle_min, increment, ranges.data(), ranges.shape(0), range_min, range_max);
           },
           "x"_a, "y"_a, "psi"_a, "angle_min"_a, "increment"_a, "ranges"_a, "range_min"_a, "range_max"_a)
      .def("virtual_scan",
           [](const HitGrid& g, double x, double y, In<double, nb::ndim<1>> angles, double max_range,
              std::uint16_t threshold) {
             double* out;
             auto arr = owned<double>(1, angles.shape(0), &out, false);
             {
               nb::gil_scoped_release release;
               g.virtual_scan(x, y, angles.data(), angles.shape(0), max_range, threshold, out);
             }
             return arr;
           },
           "x"_a, "y"_a, "angles"_a, "max_range"_a, "threshold"_a)
      .def("window",
           [](const HitGrid& g, std::int64_t ix0, std::int64_t iy0, int nx, int ny) {
             if (nx <= 0 || ny <= 0) throw std::invalid_argument("window must have positive size");
             std::uint16_t* out;
             auto arr = owned<std::uint16_t>(ny, nx, &out, true);
             {
               nb::gil_scoped_release release;
               g.window(ix0, iy0, nx, ny, out);
             }
             return arr;
           },
           "ix0"_a, "iy0"_a, "nx"_a, "ny"_a)
      .def("coarsen",
           [](const HitGrid& g, int factor, std::uint16_t threshold, std::int64_t cx0, std::int64_t cy0, int cnx, int cny) {
             if (cnx <= 0 || cny <= 0) throw std::invalid_argument("coarse window must have positive size");
             std::uint8_t* out;
             auto arr = owned<std::uint8_t>(cny, cnx, &out, true);
             {
               nb::gil_scoped_release release;
               g.coarsen(factor, threshold, cx0, cy0, cnx, cny, out);
             }
             return arr;
           },
           "factor"_a, "threshold"_a, "cx0"_a, "cy0"_a, "cnx"_a, "cny"_a);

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
}
