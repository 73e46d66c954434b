#pragma once
// A region of skin as a height field over its own plane, rasterised: in the region's frame (origin, a, b
// in the plane, n out of the skin) each cell of the (s, t) grid holds the surface height h and whether it
// lies on the region. Used by the shot layout for lattice construction and for the disk-inside test.
//  - height: from the region points within two point spacings of the cell, each extrapolated to the cell
//    along its tangent plane (first order, from its normal), Gaussian-weighted; cells beyond that reach take
//    the nearest filled cell's height, so the surface extends flat past the region's edge;
//  - on the region: where points of other regions lie about at the same height, the region's points
//    outweigh theirs in a Gaussian vote (a kernel 2.5 spacings wide, at most voteWidthLimit), which draws a
//    smooth outline through a random sampling where the nearest point alone draws a ragged one; elsewhere
//    the nearest region point is within half a spacing (plus half a cell); then the sampling holes are
//    closed (and small enclosed holes that no outvoting point lies in filled);
//  - the other points near each region cell, at any height, for the test that no disk holds one.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "pipeline/point_index.hpp"

namespace skinlaser::detail {

struct RegionFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::UnitX();  ///< along the rows
  Eigen::Vector3d b = Eigen::Vector3d::UnitY();  ///< across the rows
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  ///< out of the skin

  Eigen::Vector3d toLocal(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    return {d.dot(a), d.dot(b), d.dot(n)};
  }
  Eigen::Vector3d toWorld(double s, double t, double h) const { return origin + s * a + t * b + h * n; }
};

struct RegionRasterParams {
  double cell = 0.00025;                ///< m
  double pointSpacing = 0.0005;         ///< m, median nearest-neighbour distance of the region's points
  double holeRadius = 0.001;            ///< m, sampling holes up to this radius are closed
  double maxHoleArea = 4e-6;            ///< m^2, larger enclosed holes without other points stay holes
  double margin = 0.004;                ///< m, the grid extends this far past the region's points
  double otherHeightTolerance = 0.004;  ///< m, other points farther off the region's surface do not bound it
  double clearanceReach = 0.002;        ///< m, the largest radius otherWithin answers for
  double voteScale = 2.5;               ///< the outline's vote: Gaussian kernel exp(-d^2 / (scale spacing)^2)
  double voteWidthLimit = 0.002;        ///< m, the most that kernel's width (scale spacing) may be
};

class RegionRaster {
 public:
  /// `local`/`normals`: the region's points and normals in the frame; `others`: points that bound the
  /// region; `shared`: points of neighbouring regions that a disk may cover but no shot centre may sit on
  /// (all in the frame).
  RegionRaster(std::span<const Eigen::Vector3d> local, std::span<const Eigen::Vector3d> normals,
               std::span<const Eigen::Vector3d> others, std::span<const Eigen::Vector3d> shared,
               const RegionRasterParams& params);

  // The lookups below run millions of times per plan: defined here, to be inlined.
  bool inGrid(double s, double t) const { return s >= m_s0 && s < sEnd() && t >= m_t0 && t < tEnd(); }
  /// On the region (nearest cell).
  bool onRegion(double s, double t) const {
    const auto k = cellAt(s, t);
    return k && m_mask[*k] != 0;
  }
  /// On the region or a shared neighbour (what a disk may cover).
  bool onSelection(double s, double t) const {
    const auto k = cellAt(s, t);
    return k && m_selection[*k] != 0;
  }
  /// m, distance (in the plane) from (s, t) to the nearest cell off the region; 0 off the region.
  double edgeDistance(double s, double t) const {
    const auto k = cellAt(s, t);
    return k ? m_edge[*k] : 0.0;
  }
  /// m, the same for the region with its shared neighbours (what a disk may cover).
  double selectionEdgeDistance(double s, double t) const {
    const auto k = cellAt(s, t);
    return k ? m_selectionEdge[*k] : 0.0;
  }
  /// Some other point (at any height) lies within r (3D) of `local` (a point in the frame over (s, t) near
  /// the surface); r at most RegionRasterParams::clearanceReach.
  bool otherWithin(double s, double t, const Eigen::Vector3d& local, double r) const;
  /// Surface height, bilinear between cell centres (clamped at the grid's edge).
  double height(double s, double t) const {
    if (m_cols < 2 || m_rows < 2) return m_height[0];
    const double fc = std::clamp((s - m_s0) / m_cell - 0.5, 0.0, static_cast<double>(m_cols - 1));
    const double fr = std::clamp((t - m_t0) / m_cell - 0.5, 0.0, static_cast<double>(m_rows - 1));
    const int c = std::min(m_cols - 2, static_cast<int>(fc)), r = std::min(m_rows - 2, static_cast<int>(fr));
    const double u = fc - c, v = fr - r;
    const double h00 = m_height[index(c, r)], h10 = m_height[index(c + 1, r)];
    const double h01 = m_height[index(c, r + 1)], h11 = m_height[index(c + 1, r + 1)];
    return (1 - v) * ((1 - u) * h00 + u * h10) + v * ((1 - u) * h01 + u * h11);
  }
  double cell() const { return m_cell; }
  double sBegin() const { return m_s0; }
  double sEnd() const { return m_s0 + m_cols * m_cell; }
  double tBegin() const { return m_t0; }
  double tEnd() const { return m_t0 + m_rows * m_cell; }
  std::size_t regionCells() const;
  int cols() const { return m_cols; }
  int rows() const { return m_rows; }
  std::size_t cellCount() const { return m_mask.size(); }
  /// The cell holding (s, t), if in the grid.
  std::optional<std::size_t> cellAt(double s, double t) const {
    if (!inGrid(s, t)) return std::nullopt;
    const int c = std::min(m_cols - 1, static_cast<int>((s - m_s0) / m_cell));
    const int r = std::min(m_rows - 1, static_cast<int>((t - m_t0) / m_cell));
    return index(c, r);
  }
  double cellS(std::size_t k) const {
    return m_s0 + (static_cast<double>(k % static_cast<std::size_t>(m_cols)) + 0.5) * m_cell;
  }
  double cellT(std::size_t k) const {
    return m_t0 + (static_cast<double>(k / static_cast<std::size_t>(m_cols)) + 0.5) * m_cell;
  }
  bool cellOnRegion(std::size_t k) const { return m_mask[k] != 0; }
  double cellEdgeDistance(std::size_t k) const { return m_edge[k]; }
  double cellSelectionEdgeDistance(std::size_t k) const { return m_selectionEdge[k]; }

 private:
  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(m_cols) + static_cast<std::size_t>(col);
  }
  std::vector<float> distanceToOff(const std::vector<std::uint8_t>& mask) const;
  /// The supported cells with sampling holes closed and small enclosed holes (without an outvoted cell)
  /// filled, less the outvoted cells.
  std::vector<std::uint8_t> closedMask(const std::vector<std::uint8_t>& supported,
                                       const std::vector<std::uint8_t>& outvoted,
                                       const RegionRasterParams& params) const;
  double m_cell = 0, m_s0 = 0, m_t0 = 0;
  int m_cols = 0, m_rows = 0;
  std::vector<std::uint8_t> m_mask, m_selection;
  std::vector<float> m_height, m_edge, m_selectionEdge;
  /// Per region cell: 3D distance from the surface over its centre to the nearest other point, at most
  /// clearanceReach and two cells (that where none is nearer; infinite where none projects that near).
  std::vector<float> m_clearance;
  std::unique_ptr<const PointIndex> m_others;  ///< the other points, in the frame
};

}  // namespace skinlaser::detail
