// Python bindings of walls as segments: ray casts, disc checks, rasterising.
#include "common.hpp"
#include "rotornav/raycast.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_raycast(nb::module_& m) {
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
}

}  // namespace rotornav::bindings
