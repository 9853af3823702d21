// A bitmap over the mission area for measuring the union of discs (internal to sim/).
// Cell (i, j) covers [i·c, (i+1)·c) x [j·c, (j+1)·c); a disc covers the cell when it contains the
// cell's centre. Adding a disc marks its cells row by row (an x-interval per row), so the cost is
// proportional to the disc's area in cells.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mforge::sim::detail {

class CoverageGrid {
 public:
  CoverageGrid(double width, double height, double cell)
      : cell_(cell),
        nx_(std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(width / cell)))),
        ny_(std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(height / cell)))),
        width_(width),
        height_(height),
        bits_(nx_ * ny_, 0) {
    // Cells that stick out of the area (last row/column) are counted by the part inside: keep it
    // simple by counting only cells whose centre is inside the area.
    for (std::size_t j = 0; j < ny_; ++j)
      for (std::size_t i = 0; i < nx_; ++i)
        if (centre(i) < width_ && centreY(j) < height_) ++total_;
  }

  // Cells newly covered if the disc were added (mark = false) or after adding it (mark = true).
  std::size_t add(double cx, double cy, double r, bool mark) {
    std::size_t fresh = 0;
    if (!(r > 0)) return 0;
    long j0 = std::max(0L, static_cast<long>(std::floor((cy - r) / cell_ - 0.5)));
    long j1 = std::min(static_cast<long>(ny_) - 1, static_cast<long>(std::ceil((cy + r) / cell_ + 0.5)));
    for (long j = j0; j <= j1; ++j) {
      double y = centreY(static_cast<std::size_t>(j));
      if (y >= height_) continue;
      double dy = y - cy;
      double h2 = r * r - dy * dy;
      if (h2 < 0) continue;
      double h = std::sqrt(h2);
      // centres x = (i + 0.5)·c within [cx - h, cx + h]
      long i0 = std::max(0L, static_cast<long>(std::ceil((cx - h) / cell_ - 0.5)));
      long i1 = std::min(static_cast<long>(nx_) - 1, static_cast<long>(std::floor((cx + h) / cell_ - 0.5)));
      std::uint8_t* row = bits_.data() + static_cast<std::size_t>(j) * nx_;
      for (long i = i0; i <= i1; ++i) {
        if (centre(static_cast<std::size_t>(i)) >= width_) continue;
        if (!row[i]) {
          ++fresh;
          if (mark) row[i] = 1;
        }
      }
    }
    if (mark) covered_ += fresh;
    return fresh;
  }

  std::size_t covered() const { return covered_; }
  std::size_t total() const { return total_; }
  double fraction() const { return total_ ? static_cast<double>(covered_) / static_cast<double>(total_) : 0.0; }

 private:
  double centre(std::size_t i) const { return (static_cast<double>(i) + 0.5) * cell_; }
  double centreY(std::size_t j) const { return (static_cast<double>(j) + 0.5) * cell_; }

  double cell_;
  std::size_t nx_, ny_;
  double width_, height_;
  std::vector<std::uint8_t> bits_;
  std::size_t covered_ = 0;
  std::size_t total_ = 0;
};

}  // namespace mforge::sim::detail
