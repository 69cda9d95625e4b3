#include "rotornav/astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rotornav {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The state byte of each cell of the padded raster: blocked, closed, reached, and in its
// top bits the step (0 to 7, as Search::kDr, kDc) by which the cell's g was reached, which
// names its parent in plain A* without a parent array (a search's memory traffic is its
// cost). A cell's g is valid only once it is reached, so a search starts without clearing
// it: a 512 x 512 map would cost more to clear than to search.
constexpr std::uint8_t kBlocked = 1, kClosed = 2, kReached = 4;
constexpr int kStepShift = 3;

// Open-list entries: f and the cell. Smallest f first.
struct Node {
  double f;
  std::int32_t v;
};

// "a comes after b", for std's max-heaps; a function object, so that the heap inlines it.
struct After {
  bool operator()(const Node& a, const Node& b) const { return b.f < a.f; }
};

// The open list as buckets of f. With a consistent heuristic every entry's f lies within
// 2 step costs (< 3 cells) of the smallest, so a ring of buckets 1/256 cell wide holds them
// all, and a bitmap of the non-empty buckets finds the smallest: much cheaper than a heap
// over the whole list. Entries beyond the ring (the long steps of jump point search) wait in
// a heap until the ring reaches them.
// f is always a + b sqrt(2) with whole a and b, and in open space the octile heuristic is
// exact, so thousands of entries share one f. A bucket therefore keeps one stack per
// distinct f (rarely more than a few): the smallest f comes first, exactly, and among
// equal f the newest (deepest) cell, which any order of ties allows and which reaches the
// goal soonest. A heap per bucket spent half the search sorting those ties.
class OpenList {
 public:
  void clear() {
    for (std::size_t w = 0; w < kWords; ++w)
      for (std::uint64_t m = nonempty_[w]; m; m &= m - 1) bucket_[64 * w + __builtin_ctzll(m)].clear();
    std::fill(std::begin(nonempty_), std::end(nonempty_), 0);
    far_.clear();
    size_ = 0;
  }
  bool empty() const { return size_ == 0 && far_.empty(); }
  void push(const Node& x) {
    if (empty()) cur_ = key(x.f);
    const std::int64_t k = std::max(key(x.f), cur_);  // below cur_ only by rounding: still first in its bucket
    if (k >= cur_ + kRing) {
      far_.push_back(x);
      std::push_heap(far_.begin(), far_.end(), After{});
    } else {
      put(k, x);
    }
  }
  Node pop() {
    cur_ = size_ == 0 ? key(far_.front().f) : cur_ + distance_to_next();
    // The ring now reaches further: take in the far entries it covers (none precedes cur_).
    while (!far_.empty() && key(far_.front().f) < cur_ + kRing) {
      const Node x = far_.front();
      std::pop_heap(far_.begin(), far_.end(), After{});
      far_.pop_back();
      put(key(x.f), x);
    }
    const std::size_t i = static_cast<std::size_t>(cur_ & (kRing - 1));
    Bucket& b = bucket_[i];
    const Node x = b.pop();
    if (b.empty()) nonempty_[i / 64] &= ~(std::uint64_t{1} << (i % 64));
    --size_;
    return x;
  }

 private:
  // The entries of one bucket: a stack of cells for each distinct f. Emptied stacks keep
  // their memory for the next f.
  class Bucket {
   public:
    bool empty() const { return n_ == 0; }
    void clear() {
      for (std::size_t j = 0; j < n_; ++j) tie_[j].cells.clear();
      n_ = 0;
    }
    void push(const Node& x) {
      for (std::size_t j = 0; j < n_; ++j)
        if (std::abs(tie_[j].f - x.f) <= kSame * tie_[j].f) {  // the same a + b sqrt(2), summed in another order
          tie_[j].cells.push_back(x.v);
          return;
        }
      if (n_ == tie_.size()) tie_.emplace_back();
      tie_[n_].f = x.f;
      tie_[n_].cells.assign(1, x.v);
      ++n_;
    }
    Node pop() {
      std::size_t j = 0;
      for (std::size_t q = 1; q < n_; ++q)
        if (tie_[q].f < tie_[j].f) j = q;
      Tie& t = tie_[j];
      const Node x{t.f, t.cells.back()};
      t.cells.pop_back();
      if (t.cells.empty()) std::swap(t, tie_[--n_]);  // moves the memory, not the cells
      return x;
    }

   private:
    static constexpr double kSame = 1e-12;  // relative: rounding, far below the gaps between distinct a + b sqrt(2)
    struct Tie {
      double f = 0;
      std::vector<std::int32_t> cells;
    };
    std::vector<Tie> tie_;
    std::size_t n_ = 0;  // tie_[0, n_) hold cells
  };

  static constexpr int kPerCell = 256;         // buckets per cell of f
  static constexpr std::int64_t kRing = 1024;  // a power of two above 2 sqrt(2) kPerCell
  static constexpr std::size_t kWords = kRing / 64;
  static std::int64_t key(double f) { return static_cast<std::int64_t>(f * kPerCell); }
  void put(std::int64_t k, const Node& x) {
    const std::size_t i = static_cast<std::size_t>(k & (kRing - 1));
    bucket_[i].push(x);
    nonempty_[i / 64] |= std::uint64_t{1} << (i % 64);
    ++size_;
  }
  // Buckets from cur_ to the first non-empty one, round the ring (the ring is not empty).
  std::int64_t distance_to_next() const {
    const std::size_t i = static_cast<std::size_t>(cur_ & (kRing - 1));
    std::size_t w = i / 64;
    std::uint64_t m = nonempty_[w] & (~std::uint64_t{0} << (i % 64));
    while (m == 0) {  // back at the first word, its low bits (the ring's far end) count too
      w = (w + 1) % kWords;
      m = nonempty_[w];
    }
    const std::size_t j = 64 * w + __builtin_ctzll(m);
    return static_cast<std::int64_t>((j + kRing - i) % kRing);
  }
  Bucket bucket_[kRing];
  std::uint64_t nonempty_[kWords] = {};
  std::vector<Node> far_;
  std::int64_t cur_ = 0;  // the bucket key of the smallest f
  std::size_t size_ = 0;  // entries in the ring
};

// The scratch of one thread's searches, kept between calls.
struct Workspace {
  std::vector<std::uint8_t> state;   // the raster with a blocked border, as kBlocked, kClosed, kReached and the step
  std::vector<double> g;             // path cost from the start, in cells
  std::vector<std::int32_t> parent;  // the jump point g came from (jump point search only)
  OpenList open;
};

// One A* search over the padded raster (W columns), start s and goal t.
class Search {
 public:
  Search(Workspace& ws, int W, std::int32_t s, std::int32_t t, int r1, int c1, bool octile, bool jump)
      : state_(ws.state.data()), g_(ws.g.data()), parent_(ws.parent.data()), open_(ws.open), W_(W), s_(s), t_(t),
        r1_(r1), c1_(c1), octile_(octile), jump_(jump) {}

  bool closed(std::int32_t v) const { return state_[v] & kClosed; }
  double g(std::int32_t v) const { return state_[v] & kReached ? g_[v] : kInf; }
  // The cell v's g came from: -1 for the start or a cell not reached.
  std::int32_t parent(std::int32_t v) const {
    if (v == s_ || !(state_[v] & kReached)) return -1;
    if (jump_) return parent_[v];
    const int k = state_[v] >> kStepShift;
    return v - kDr[k] * W_ - kDc[k];
  }

  // Plain A*: every free neighbour of each expanded cell.
  void run_plain(AStarResult& out) {
    relax(s_, s_ / W_, s_ % W_, -1, 0, 0.0);
    for (std::int32_t u; (u = expand_next(out)) >= 0;) {
      const double gu = g_[u];
      const int ur = u / W_, uc = u % W_;
      // The four side cells: a diagonal step needs both of its sides free (no corner cutting).
      const std::uint8_t down = state_[u + W_], up = state_[u - W_], right = state_[u + 1], left = state_[u - 1];
      auto open = [&](std::uint8_t st) { return static_cast<unsigned>(!(st & (kBlocked | kClosed))); };
      auto wall = [](std::uint8_t st) { return static_cast<unsigned>(st & kBlocked); };
      // The steps that may improve a neighbour, as bits in kDr, kDc's order: computed without
      // branches, since on a cluttered map each test is a coin toss for the branch predictor.
      const unsigned steps = open(down) | open(up) << 1 | open(right) << 2 | open(left) << 3 |
                             (open(state_[u + W_ + 1]) & !(wall(down) | wall(right))) << 4 |
                             (open(state_[u + W_ - 1]) & !(wall(down) | wall(left))) << 5 |
                             (open(state_[u - W_ + 1]) & !(wall(up) | wall(right))) << 6 |
                             (open(state_[u - W_ - 1]) & !(wall(up) | wall(left))) << 7;
      for (unsigned m = steps; m; m &= m - 1) {
        const int k = __builtin_ctz(m);
        relax(u + kDr[k] * W_ + kDc[k], ur + kDr[k], uc + kDc[k], u, k, gu + (k < 4 ? 1.0 : kSqrt2));
      }
    }
  }

  // Jump point search (Harabor and Grastien, 2011) in its form for grids where a diagonal
  // step needs both side cells free: from each expanded jump point, the directions the
  // pruning rules keep are followed in straight or diagonal lines until a cell with a
  // forced neighbour, the goal, or (diagonally) a cell from which a straight line finds
  // one. It expands far fewer nodes than A* and finds paths of the same, optimal, length.
  void run_jump(AStarResult& out) {
    relax(s_, s_ / W_, s_ % W_, -1, 0, 0.0);
    for (std::int32_t u; (u = expand_next(out)) >= 0;) {
      int dirs[8][2], nd = 0;
      auto add = [&](int a, int b) { dirs[nd][0] = a; dirs[nd][1] = b; ++nd; };
      if (u == s_) {  // the start: every direction
        for (int a = -1; a <= 1; ++a)
          for (int b = -1; b <= 1; ++b) {
            if (a == 0 && b == 0) continue;
            if (a != 0 && b != 0 && !(free(u + a * W_) && free(u + b))) continue;
            if (free(u + a * W_ + b)) add(a, b);
          }
      } else {
        const int step = state_[u] >> kStepShift, dr = kDr[step], dc = kDc[step];  // the direction u was reached in
        if (dr != 0 && dc != 0) {
          const bool vert = free(u + dr * W_), hor = free(u + dc);
          if (vert) add(dr, 0);
          if (hor) add(0, dc);
          if (vert && hor) add(dr, dc);
        } else if (dc != 0) {
          const bool next = free(u + dc), up = free(u - W_), down = free(u + W_);
          if (next) {
            add(0, dc);
            if (up) add(-1, dc);
            if (down) add(1, dc);
          }
          if (up) add(-1, 0);
          if (down) add(1, 0);
        } else {
          const bool next = free(u + dr * W_), left = free(u - 1), right = free(u + 1);
          if (next) {
            add(dr, 0);
            if (left) add(dr, -1);
            if (right) add(dr, 1);
          }
          if (left) add(0, -1);
          if (right) add(0, 1);
        }
      }
      const int ur = u / W_, uc = u % W_;
      const double gu = g_[u];
      for (int k = 0; k < nd; ++k) {
        const int a = dirs[k][0], b = dirs[k][1];
        const std::int32_t v = (a != 0 && b != 0) ? diagonal(u, a, b) : straight(u, a, b);
        if (v < 0 || (state_[v] & kClosed)) continue;
        const int vr = v / W_, vc = v % W_, steps = std::max(std::abs(vr - ur), std::abs(vc - uc));
        relax(v, vr, vc, u, step_index(a, b), gu + steps * ((a != 0 && b != 0) ? kSqrt2 : 1.0));
      }
    }
  }

 private:
  static constexpr int kDr[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDc[8] = {0, 0, 1, -1, 1, -1, 1, -1};

  // Takes the best open cell, skipping stale entries, and closes it: the cell to expand, or
  // -1 once the goal is closed or the open list is empty.
  std::int32_t expand_next(AStarResult& out) {
    while (!open_.empty()) {
      const std::int32_t u = open_.pop().v;
      if (state_[u] & kClosed) continue;  // closed already: a stale entry
      state_[u] |= kClosed;
      ++out.expanded;
      return u == t_ ? -1 : u;
    }
    return -1;
  }

  // The heuristic at padded cell (r, c).
  double h(int r, int c) const {
    const double dr = std::abs(r - r1_), dc = std::abs(c - c1_);
    return octile_ ? std::max(dr, dc) + (kSqrt2 - 1.0) * std::min(dr, dc) : std::sqrt(dr * dr + dc * dc);
  }

  // Reaches v, at padded (r, c), from u by a step (or line) in direction `step` at cost ng:
  // kept and queued when it beats v's best so far. v is neither blocked nor closed.
  void relax(std::int32_t v, int r, int c, std::int32_t u, int step, double ng) {
    if ((state_[v] & kReached) && ng >= g_[v]) return;
    state_[v] = static_cast<std::uint8_t>(kReached | (step << kStepShift));
    g_[v] = ng;
    if (jump_) parent_[v] = u;
    open_.push({ng + h(r, c), v});
  }

  // The index in kDr, kDc of the direction (dr, dc).
  static int step_index(int dr, int dc) {
    for (int k = 0;; ++k)
      if (kDr[k] == dr && kDc[k] == dc) return k;
  }

  bool free(std::int32_t v) const { return !(state_[v] & kBlocked); }

  // A straight line from u: the first jump point, or -1.
  std::int32_t straight(std::int32_t u, int dr, int dc) const {
    const std::int32_t d = dr * W_ + dc;
    for (std::int32_t v = u + d;; v += d) {
      if (!free(v)) return -1;
      if (v == t_) return v;
      if (dc != 0) {
        if ((free(v - W_) && !free(v - W_ - dc)) || (free(v + W_) && !free(v + W_ - dc))) return v;
      } else {
        if ((free(v - 1) && !free(v - 1 - dr * W_)) || (free(v + 1) && !free(v + 1 - dr * W_))) return v;
      }
    }
  }

  // A diagonal line from u (its first step allowed): the first jump point, or -1.
  std::int32_t diagonal(std::int32_t u, int dr, int dc) const {
    for (std::int32_t v = u + dr * W_ + dc;; v += dr * W_ + dc) {
      if (!free(v)) return -1;
      if (v == t_) return v;
      if (straight(v, dr, 0) >= 0 || straight(v, 0, dc) >= 0) return v;
      if (!(free(v + dc) && free(v + dr * W_))) return -1;  // no corner cutting
    }
  }

  std::uint8_t* state_;
  double* g_;
  std::int32_t* parent_;
  OpenList& open_;
  int W_;
  std::int32_t s_, t_;
  int r1_, c1_;  // the goal in padded coordinates
  bool octile_;
  bool jump_;
};

}  // namespace

AStarResult astar(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, int r1, int c1,
                  int heuristic, bool jump) {
  AStarResult out;
  auto inside_free = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !blocked[static_cast<std::size_t>(r) * cols + c];
  };
  if (!inside_free(r0, c0) || !inside_free(r1, c1)) return out;
  thread_local Workspace ws;
  // The raster with a blocked border of one cell, so that no step needs a bounds check.
  const int W = cols + 2;
  const std::size_t n = static_cast<std::size_t>(rows + 2) * W;
  ws.state.assign(n, kBlocked);
  for (int r = 0; r < rows; ++r)  // any non-zero input is blocked; the other state bits start clear
    std::transform(blocked + static_cast<std::size_t>(r) * cols, blocked + static_cast<std::size_t>(r + 1) * cols,
                   ws.state.begin() + static_cast<std::ptrdiff_t>((r + 1) * W + 1),
                   [](std::uint8_t b) { return b != 0 ? kBlocked : std::uint8_t{0}; });
  if (ws.g.size() < n) ws.g.resize(n);
  if (jump && ws.parent.size() < n) ws.parent.resize(n);
  ws.open.clear();
  // Rasters above 4M cells (about 50 MB of records) give their memory back after the search.
  struct Release {
    Workspace& ws;
    bool big;
    ~Release() {
      if (big) ws = Workspace();
    }
  } release{ws, n > (std::size_t{1} << 22)};
  const std::int32_t s = (r0 + 1) * W + c0 + 1, t = (r1 + 1) * W + c1 + 1;
  Search search(ws, W, s, t, r1 + 1, c1 + 1, heuristic == 1, jump);
  if (jump)
    search.run_jump(out);
  else
    search.run_plain(out);
  if (!search.closed(t)) return out;
  out.found = true;
  out.length = search.g(t);
  std::vector<std::int32_t> rev;
  for (std::int32_t v = t;; v = search.parent(v)) {
    const std::int32_t p = v == s ? -1 : search.parent(v);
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
