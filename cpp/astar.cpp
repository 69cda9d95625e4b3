#include "astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rotornav {

AStarResult astar(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, int r1, int c1,
                  int heuristic) {
  AStarResult out;
  auto inside_free = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !blocked[static_cast<std::size_t>(r) * cols + c];
  };
  if (!inside_free(r0, c0) || !inside_free(r1, c1)) return out;
  // A copy with a blocked border of one cell: neighbours need no bounds checks.
  const int W = cols + 2;
  const std::size_t n = static_cast<std::size_t>(rows + 2) * W;
  std::vector<std::uint8_t> wall(n, 1);
  for (int r = 0; r < rows; ++r)
    std::copy(blocked + static_cast<std::size_t>(r) * cols, blocked + static_cast<std::size_t>(r + 1) * cols,
              wall.begin() + static_cast<std::ptrdiff_t>((r + 1) * W + 1));
  constexpr double kSqrt2 = 1.4142135623730951;
  auto h = [&](int r, int c) {
    const double dr = std::abs(r - r1), dc = std::abs(c - c1);
    if (heuristic == 1) return std::max(dr, dc) + (kSqrt2 - 1.0) * std::min(dr, dc);
    return std::sqrt(dr * dr + dc * dc);
  };
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<double> hv(n, -1.0);  // heuristic of each cell, once computed
  struct Node {
    double f, g;
    std::int32_t v;
  };
  // Smallest f first; among equal f the deeper node (larger g), which expands fewer nodes.
  auto worse = [](const Node& a, const Node& b) { return a.f > b.f || (a.f == b.f && a.g < b.g); };
  std::vector<Node> heap;
  heap.reserve(1024);
  const std::int32_t s = (r0 + 1) * W + c0 + 1, t = (r1 + 1) * W + c1 + 1;
  g[s] = 0.0;
  heap.push_back({h(r0, c0), 0.0, s});
  const int dr[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  const int dc[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const double cost[8] = {1, 1, 1, 1, kSqrt2, kSqrt2, kSqrt2, kSqrt2};
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), worse);
    const Node u = heap.back();
    heap.pop_back();
    if (u.g > g[u.v]) continue;  // a stale entry: the cell was reached more cheaply since
    ++out.expanded;
    if (u.v == t) break;
    const int ur = u.v / W - 1, uc = u.v % W - 1;
    for (int k = 0; k < 8; ++k) {
      const std::int32_t v = u.v + dr[k] * W + dc[k];
      if (wall[v]) continue;
      if (k >= 4 && (wall[u.v + dr[k] * W] || wall[u.v + dc[k]])) continue;  // no corner cutting
      const double ng = u.g + cost[k];
      if (ng < g[v]) {
        if (!(hv[v] >= 0.0)) hv[v] = h(ur + dr[k], uc + dc[k]);  // once per cell: the sqrt is dear
        g[v] = ng;
        parent[v] = u.v;
        heap.push_back({ng + hv[v], ng, v});
        std::push_heap(heap.begin(), heap.end(), worse);
      }
    }
  }
  if (!std::isfinite(g[t])) return out;
  out.found = true;
  out.length = g[t];
  std::vector<std::int32_t> rev;
  for (std::int32_t v = t; v >= 0; v = parent[v]) {
    rev.push_back(v % W - 1);
    rev.push_back(v / W - 1);
    if (v == s) break;
  }
  out.path.assign(rev.rbegin(), rev.rend());  // (row, col) pairs from the start
  return out;
}

void bfs_steps(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, bool eight,
               std::int32_t* dist) {
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  std::fill(dist, dist + n, -1);
  if (r0 < 0 || c0 < 0 || r0 >= rows || c0 >= cols) return;
  const std::size_t s = static_cast<std::size_t>(r0) * cols + c0;
  if (blocked[s]) return;
  auto free_at = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !blocked[static_cast<std::size_t>(r) * cols + c];
  };
  static const int dr[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int dc[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  std::vector<std::uint32_t> queue;
  queue.reserve(1024);
  queue.push_back(static_cast<std::uint32_t>(s));
  dist[s] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int r = static_cast<int>(queue[head] / cols), c = static_cast<int>(queue[head] % cols);
    const std::int32_t d = dist[queue[head]] + 1;
    for (int k = 0; k < (eight ? 8 : 4); ++k) {
      const int rr = r + dr[k], cc = c + dc[k];
      if (!free_at(rr, cc)) continue;
      if (k >= 4 && !(free_at(r + dr[k], c) && free_at(r, c + dc[k]))) continue;  // no corner cutting
      const std::size_t q = static_cast<std::size_t>(rr) * cols + cc;
      if (dist[q] >= 0) continue;
      dist[q] = d;
      queue.push_back(static_cast<std::uint32_t>(q));
    }
  }
}

int label_regions(const std::uint8_t* blocked, int rows, int cols, std::int32_t* labels) {
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  std::fill(labels, labels + n, -1);
  std::vector<std::uint32_t> stack;
  int next = 0;
  for (std::size_t s = 0; s < n; ++s) {
    if (blocked[s] || labels[s] >= 0) continue;
    labels[s] = next;
    stack.push_back(static_cast<std::uint32_t>(s));
    while (!stack.empty()) {
      const std::uint32_t q = stack.back();
      stack.pop_back();
      const int r = static_cast<int>(q / cols), c = static_cast<int>(q % cols);
      const int nr[4] = {r + 1, r - 1, r, r}, nc[4] = {c, c, c + 1, c - 1};
      for (int k = 0; k < 4; ++k) {
        if (nr[k] < 0 || nc[k] < 0 || nr[k] >= rows || nc[k] >= cols) continue;
        const std::size_t p = static_cast<std::size_t>(nr[k]) * cols + nc[k];
        if (blocked[p] || labels[p] >= 0) continue;
        labels[p] = next;
        stack.push_back(static_cast<std::uint32_t>(p));
      }
    }
    ++next;
  }
  return next;
}

}  // namespace rotornav
