#pragma once
// Meshing of the star-shaped head: the surface radius is found along rays from the head's centre on
// a longitude/latitude grid; the grid becomes the mesh and its UV layout (u: longitude, the face at
// u = 0.5; v: latitude, the crown at v = 0).
#include <array>
#include <vector>

#include "head_shape.hpp"
#include "pipeline/mesh.hpp"

namespace skinlaser::assets {

struct RadialGrid {
  int columns = 0;  ///< longitude samples, the seam column repeated (columns + 1 stored)
  int rows = 0;     ///< latitude samples between the poles
  Eigen::Vector3d center;
  std::vector<double> radius;  ///< (columns + 1) * rows, row-major
  double topRadius = 0, bottomRadius = 0;

  double at(int c, int r) const { return radius[std::size_t(r) * (columns + 1) + c]; }
  /// Longitude in [-pi, pi] (0 faces +z), latitude in [-pi/2, pi/2].
  double longitude(int c) const;
  double latitude(int r) const;
  /// Bilinear radius at a direction given by longitude/latitude.
  double radiusAt(double lon, double lat) const;
};

Eigen::Vector3d directionOf(double lon, double lat);

RadialGrid sampleRadialGrid(const HeadShape& shape, int columns, int rows);
TriangleMesh meshFromGrid(const RadialGrid& grid);

/// Landmarks on the surface: the canonical 2D positions cast along -z onto the front of the head.
std::array<Eigen::Vector3d, 68> surfaceLandmarks(const HeadShape& shape);

}  // namespace skinlaser::assets
