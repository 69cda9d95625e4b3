#include "astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rotornav {

namespace {

// Jump point search (Harabor and Grastien, 2011) in its form for grids where a diagonal
// step needs both side cells free: from each expanded jump point, the directions the
// pruning rules keep are followed in straight or diagonal lines until a cell with a forced
// neighbour, the goal, or (diagonally) a cell from which a straight line finds one. It
// expands far fewer nodes than A* and finds paths of the same, optimal, length.
template <class Push, class Pop, class Heap, class H>
void jump_point_search(const std::vector<std::uint8_t>& state_in, int W, std::int32_t s, std::int32_t t,
                       std::vector<double>& g, std::vector<std::int32_t>& parent, Push& push, Pop& pop,
                       Heap& heap, H& h, AStarResult& out) {
  std::vector<std::uint8_t>& state = const_cast<std::vector<std::uint8_t>&>(state_in);
  constexpr double kSqrt2 = 1.4142135623730951;
  auto free = [&](std::int32_t v) { return state[v] != 1; };  // closed cells are free cells
  // A straight line from u: the first jump point, or -1.
  auto straight = [&](std::int32_t u, int dr, int dc) -> std::int32_t {
    const std::int32_t d = dr * W + dc;
    for (std::int32_t v = u + d;; v += d) {
      if (!free(v)) return -1;
      if (v == t) return v;
      if (dc != 0) {
        if ((free(v - W) && !free(v - W - dc)) || (free(v + W) && !free(v + W - dc))) return v;
      } else {
        if ((free(v - 1) && !free(v - 1 - dr * W)) || (free(v + 1) && !free(v + 1 - dr * W))) return v;
      }
    }
  };
  // A diagonal line from u (its first step allowed): the first jump point, or -1.
  auto diagonal = [&](std::int32_t u, int dr, int dc) -> std::int32_t {
    for (std::int32_t v = u + dr * W + dc;; v += dr * W + dc) {
      if (!free(v)) return -1;
      if (v == t) return v;
      if (straight(v, dr, 0) >= 0 || straight(v, 0, dc) >= 0) return v;
      if (!(free(v + dc) && free(v + dr * W))) return -1;  // no corner cutting
    }
  };
  while (!heap.empty()) {
    const std::int32_t u = pop().v;
    if (state[u] == 2) continue;
    state[u] = 2;
    ++out.expanded;
    if (u == t) return;
    const std::int32_t p = parent[u];
    int dirs[8][2], nd = 0;
    auto add = [&](int a, int b) { dirs[nd][0] = a; dirs[nd][1] = b; ++nd; };
    if (p < 0) {  // the start: every direction
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b) {
          if (a == 0 && b == 0) continue;
          if (a != 0 && b != 0 && !(free(u + a * W) && free(u + b))) continue;
          if (free(u + a * W + b)) add(a, b);
        }
    } else {
      const int dr = (u / W > p / W) - (u / W < p / W), dc = (u % W > p % W) - (u % W < p % W);
      if (dr != 0 && dc != 0) {
        const bool vert = free(u + dr * W), hor = free(u + dc);
        if (vert) add(dr, 0);
        if (hor) add(0, dc);
        if (vert && hor) add(dr, dc);
      } else if (dc != 0) {
        const bool next = free(u + dc), up = free(u - W), down = free(u + W);
        if (next) {
          add(0, dc);
          if (up) add(-1, dc);
          if (down) add(1, dc);
        }
        if (up) add(-1, 0);
        if (down) add(1, 0);
      } else {
        const bool next = free(u + dr * W), left = free(u - 1), right = free(u + 1);
        if (next) {
          add(dr, 0);
          if (left) add(dr, -1);
          if (right) add(dr, 1);
        }
        if (left) add(0, -1);
        if (right) add(0, 1);
      }
    }
    const int ur = u / W, uc = u % W;
    for (int k = 0; k < nd; ++k) {
      const int a = dirs[k][0], b = dirs[k][1];
      const std::int32_t v = (a != 0 && b != 0) ? diagonal(u, a, b) : straight(u, a, b);
      if (v < 0 || state[v] == 2) continue;
      const int steps = std::max(std::abs(v / W - ur), std::abs(v % W - uc));
      const double ng = g[u] + steps * ((a != 0 && b != 0) ? kSqrt2 : 1.0);
      if (ng < g[v]) {
        g[v] = ng;
        parent[v] = u;
        push({ng + h(v / W - 1, v % W - 1), static_cast<float>(ng), v});
      }
    }
  }
}

}  // namespace

AStarResult astar(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, int r1, int c1,
                  int heuristic, bool jump) {
  AStarResult out;
  auto inside_free = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !blocked[static_cast<std::size_t>(r) * cols + c];
  };
  if (!inside_free(r0, c0) || !inside_free(r1, c1)) return out;
  // A copy with a blocked border of one cell (no bounds checks); 1 = blocked, 2 = closed.
  const int W = cols + 2;
  const std::size_t n = static_cast<std::size_t>(rows + 2) * W;
  std::vector<std::uint8_t> state(n, 1);
  for (int r = 0; r < rows; ++r)
    std::copy(blocked + static_cast<std::size_t>(r) * cols, blocked + static_cast<std::size_t>(r + 1) * cols,
              state.begin() + static_cast<std::ptrdiff_t>((r + 1) * W + 1));
  constexpr double kSqrt2 = 1.4142135623730951;
  const bool octile = heuristic == 1;
  auto h = [&](int r, int c) {
    const double dr = std::abs(r - r1), dc = std::abs(c - c1);
    return octile ? std::max(dr, dc) + (kSqrt2 - 1.0) * std::min(dr, dc) : std::sqrt(dr * dr + dc * dc);
  };
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<double> hcache(jump ? 0 : n);  // read only where g is finite: no fill needed
  // 16-byte open-list entries: f, g (as float, only to break ties towards the deeper
  // node) and the cell. Smallest f first.
  struct Node {
    double f;
    float g;
    std::int32_t v;
  };
  auto before = [](const Node& a, const Node& b) { return a.f < b.f || (a.f == b.f && a.g > b.g); };
  // A 4-ary heap: half the levels of a binary one, and its four children share a cache line.
  std::vector<Node> heap;
  heap.reserve(1024);
  auto push = [&](const Node& x) {
    std::size_t i = heap.size();
    heap.push_back(x);
    while (i > 0) {
      const std::size_t p = (i - 1) / 4;
      if (!before(x, heap[p])) break;
      heap[i] = heap[p];
      i = p;
    }
    heap[i] = x;
  };
  auto pop = [&]() {
    const Node top = heap.front();
    const Node last = heap.back();
    heap.pop_back();
    const std::size_t m = heap.size();
    if (m > 0) {
      std::size_t i = 0;
      while (true) {
        const std::size_t c0 = 4 * i + 1;
        if (c0 >= m) break;
        std::size_t best = c0;
        const std::size_t c1 = std::min(c0 + 4, m);
        for (std::size_t c = c0 + 1; c < c1; ++c)
          if (before(heap[c], heap[best])) best = c;
        if (!before(heap[best], last)) break;
        heap[i] = heap[best];
        i = best;
      }
      heap[i] = last;
    }
    return top;
  };
  const std::int32_t s = (r0 + 1) * W + c0 + 1, t = (r1 + 1) * W + c1 + 1;
  g[s] = 0.0;
  push({h(r0, c0), 0.0f, s});
  const int dr[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  const int dc[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  std::int32_t step[8];
  for (int k = 0; k < 8; ++k) step[k] = dr[k] * W + dc[k];
  if (jump) {
    jump_point_search(state, W, s, t, g, parent, push, pop, heap, h, out);
  }
  while (!jump && !heap.empty()) {
    const std::int32_t u = pop().v;
    if (state[u] == 2) continue;  // closed already: a stale entry
    state[u] = 2;
    ++out.expanded;
    if (u == t) break;
    const double gu = g[u];
    for (int k = 0; k < 8; ++k) {
      const std::int32_t v = u + step[k];
      if (state[v]) continue;  // blocked or closed
      double ng = gu + 1.0;
      if (k >= 4) {
        if (state[u + dr[k] * W] == 1 || state[u + dc[k]] == 1) continue;  // no corner cutting
        ng = gu + kSqrt2;
      }
      if (ng < g[v]) {
        // The heuristic of a cell once, when it is first reached (g was infinite).
        if (!std::isfinite(g[v])) hcache[v] = h(v / W - 1, v % W - 1);
        g[v] = ng;
        parent[v] = u;
        push({ng + hcache[v], static_cast<float>(ng), v});
      }
    }
  }
  if (!std::isfinite(g[t]) || state[t] != 2) return out;
  out.found = true;
  out.length = g[t];
  std::vector<std::int32_t> rev;
  for (std::int32_t v = t; v >= 0; v = parent[v]) {
    const std::int32_t p = v == s ? -1 : parent[v];
    // Jump points lie on straight or diagonal lines from their parents: fill the cells between.
    const int vr = v / W, vc = v % W;
    const int sr = p < 0 ? 0 : (p / W > vr) - (p / W < vr), sc = p < 0 ? 0 : (p % W > vc) - (p % W < vc);
    for (std::int32_t q = v; q != p; q += sr * W + sc) {
      rev.push_back(q % W - 1);
      rev.push_back(q / W - 1);
      if (p < 0) break;
    }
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
