// What the binding files share: numpy array types and conversions. The Python wrappers
// validate inputs and own the documentation; these functions trust their arguments'
// shapes only after the checks they make.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotornav/raycast.hpp"

namespace rotornav::bindings {

namespace nb = nanobind;


template <class T, class... Dims>
using In = nb::ndarray<const T, nb::c_contig, nb::device::cpu, Dims...>;
template <class T>
using Out = nb::ndarray<nb::numpy, T>;

// A fresh numpy array that owns its buffer.
template <class T>
inline Out<T> owned(std::size_t rows, std::size_t cols, T** data, bool two_d) {
  *data = new T[rows * cols]();
  nb::capsule owner(*data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  if (two_d) return Out<T>(*data, {rows, cols}, owner);
  return Out<T>(*data, {rows * cols}, owner);
}

inline std::vector<Segment> to_segments(const In<double, nb::ndim<2>>& a) {
  if (a.shape(1) != 4) throw std::invalid_argument("segments must be an (n, 4) array of x0, y0, x1, y1");
  std::vector<Segment> s(a.shape(0));
  const double* p = a.data();
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = {p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]};
  return s;
}

template <std::size_t N>
inline std::array<double, N> to_array(const In<double, nb::ndim<1>>& a, const char* what) {
  if (a.shape(0) != N) throw std::invalid_argument(std::string(what) + " must have " + std::to_string(N) + " values");
  std::array<double, N> out;
  std::copy(a.data(), a.data() + N, out.begin());
  return out;
}

template <std::size_t N>
inline Out<double> from_array(const std::array<double, N>& a) {
  double* out;
  auto arr = owned<double>(1, N, &out, false);
  std::copy(a.begin(), a.end(), out);
  return arr;
}

// One per topic, called by the module in this order.
void bind_raycast(nb::module_& m);
void bind_grid(nb::module_& m);
void bind_match(nb::module_& m);
void bind_field(nb::module_& m);
void bind_astar(nb::module_& m);
void bind_heli(nb::module_& m);

}  // namespace rotornav::bindings
