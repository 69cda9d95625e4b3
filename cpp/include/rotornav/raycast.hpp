// Exact ray and disc queries against a set of 2D wall segments, through a uniform-grid index.
#pragma once

#include <cstdint>
#include <vector>

namespace rotornav {

struct Segment {
  double ax, ay, bx, by;
};

// Walls as line segments, bucketed in a uniform grid so that a ray or a disc only tests
// the segments of the cells it touches.
class SegmentIndex {
 public:
  // cell_m <= 0 picks a cell size from the walls' extent and count.
  explicit SegmentIndex(std::vector<Segment> segments, double cell_m = 0.0);

  // Distance in m from (ox, oy) along the unit direction (dx, dy) to the first wall,
  // or +inf when no wall lies within max_range_m.
  double cast(double ox, double oy, double dx, double dy, double max_range_m) const;

  // cast() for n beams at global angles angles_rad[i]; results in out_m[i].
  void cast_many(double ox, double oy, const double* angles_rad, std::size_t n,
                 double max_range_m, double* out_m) const;

  // Distance in m from (x, y) to the nearest wall if it is below limit_m, else +inf.
  double nearest_distance(double x, double y, double limit_m) const;

  // True when no wall comes closer than radius_m to (x, y).
  bool disc_free(double x, double y, double radius_m) const {
    return nearest_distance(x, y, radius_m) >= radius_m;
  }

  const std::vector<Segment>& segments() const { return segments_; }
  double cell_m() const { return cell_; }
  double min_x() const { return x0_; }
  double min_y() const { return y0_; }
  double max_x() const { return x0_ + nx_ * cell_; }
  double max_y() const { return y0_ + ny_ * cell_; }

 private:
  std::vector<Segment> segments_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 1, ny_ = 1;
  // Compressed rows: the segment ids of cell c are ids_[start_[c] .. start_[c + 1]).
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> ids_;
};

// Marks every pixel of a (rows x cols) raster that a segment passes through; pixel
// (row, col) covers x in [x0 + col * res, x0 + (col + 1) * res) and y likewise from y0,
// row 0 at the lowest y. out has rows * cols bytes, set to 1 where a wall passes.
void rasterize_segments(const std::vector<Segment>& segments, double x0, double y0,
                        double res, int rows, int cols, std::uint8_t* out);

}  // namespace rotornav
