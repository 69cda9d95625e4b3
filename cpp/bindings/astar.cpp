// Python bindings of A*, breadth-first steps and connected regions on a raster.
#include "common.hpp"
#include "rotornav/astar.hpp"

namespace rotornav::bindings {

using namespace nb::literals;

void bind_astar(nb::module_& m) {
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

}

}  // namespace rotornav::bindings
