#include "pipeline/face_regions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>

#include "spacing_grid.hpp"

namespace skinlaser {

namespace {

const std::array<const char*, 9> kNames = {"none",     "left_cheek", "left_jaw",  "right_cheek", "right_jaw",
                                           "forehead", "nose",       "upper_lip", "custom"};

Eigen::Vector2d meanOf(const Landmarks2d& l, int first, int last) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (int i = first; i <= last; ++i) m += l[static_cast<std::size_t>(i)];
  return m / static_cast<double>(last - first + 1);
}

double signedArea(std::span<const Eigen::Vector2d> poly) {
  double a = 0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    a += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  }
  return 0.5 * a;
}

struct PreparedPolygon {
  std::vector<Eigen::Vector2d> vertices;
  Eigen::Vector2d lo, hi;
};

}  // namespace

const char* toString(FaceRegion region) {
  const auto i = static_cast<std::size_t>(region);
  return i < kNames.size() ? kNames[i] : "unknown";
}

std::optional<FaceRegion> parseFaceRegion(std::string_view name) {
  for (std::size_t i = 1; i < kNames.size(); ++i) {
    if (name == kNames[i]) return static_cast<FaceRegion>(i);
  }
  return std::nullopt;
}

const std::array<FaceRegionOutline, 7>& faceRegionTable() {
  // Indices are dlib's (iBUG 300-W, 0-based), as seen in the image: 0-16 jaw line from the image's left
  // (the patient's right), 17-21 / 22-26 brows, 27-30 nose bridge, 31-35 under the nose, 36-41 / 42-47
  // eyes, 48-59 outer lip contour (48 and 54 the mouth corners), 60-67 inner lip contour.
  static const std::array<FaceRegionOutline, 7> table = {{
      {FaceRegion::LeftCheek,
       {15, 14, 13, 12, 54, 35, 42, 47, 46, 45},
       "jaw line 15-12, mouth corner 54, nose wing 35, inner eye corner 42, lower eyelid 47-45"},
      {FaceRegion::LeftJaw, {12, 11, 10, 9, 8, 57, 56, 55, 54}, "jaw line 12-8, lower lip contour 57-54"},
      {FaceRegion::RightCheek,
       {1, 2, 3, 4, 48, 31, 39, 40, 41, 36},
       "jaw line 1-4, mouth corner 48, nose wing 31, inner eye corner 39, lower eyelid 40-36"},
      {FaceRegion::RightJaw, {4, 5, 6, 7, 8, 57, 58, 59, 48}, "jaw line 4-8, lower lip contour 57-48"},
      {FaceRegion::Forehead,
       {17, 18, 19, 20, 21, 22, 23, 24, 25, 26},
       "the brow points 17-26 moved up (from the chin 8 towards the nasion 27) by browMargin x the eye "
       "distance (lower edge), and by that plus foreheadHeight x the nasion-chin distance (upper edge)"},
      {FaceRegion::Nose, {27, 42, 35, 34, 33, 32, 31, 39}, "nasion 27, inner eye corners 42 / 39, nose wings 35-31"},
      {FaceRegion::UpperLip,
       {31, 32, 33, 34, 35, 54, 53, 52, 51, 50, 49, 48},
       "under the nose 31-35, upper lip contour 54-48"},
  }};
  return table;
}

Expected<std::vector<Eigen::Vector2d>> faceRegionPolygon(FaceRegion region, const Landmarks2d& landmarks,
                                                         const FaceRegionParams& params) {
  if (region == FaceRegion::None) return makeError(ErrorCode::InvalidArgument, "no polygon for region 'none'");
  for (const Eigen::Vector2d& p : landmarks) {
    if (!p.allFinite()) return makeError(ErrorCode::InvalidArgument, "face landmarks are not finite");
  }
  const double eyeDistance = (meanOf(landmarks, 36, 41) - meanOf(landmarks, 42, 47)).norm();
  const Eigen::Vector2d chinToNasion = landmarks[27] - landmarks[8];
  if (eyeDistance < 2.0 || chinToNasion.norm() < 2.0) {
    return makeError(ErrorCode::Degenerate, std::string(toString(region)) +
                                                ": degenerate face landmarks (eye distance " +
                                                std::to_string(eyeDistance) + " px)");
  }
  const FaceRegionOutline& row = faceRegionTable()[static_cast<std::size_t>(region) - 1];
  std::vector<Eigen::Vector2d> poly;
  if (region == FaceRegion::Forehead) {
    const Eigen::Vector2d up = chinToNasion.normalized();
    const double low = params.browMargin * eyeDistance;
    const double high = low + params.foreheadHeight * chinToNasion.norm();
    for (int i : row.landmarks) poly.push_back(landmarks[static_cast<std::size_t>(i)] + low * up);
    for (auto it = row.landmarks.rbegin(); it != row.landmarks.rend(); ++it) {
      poly.push_back(landmarks[static_cast<std::size_t>(*it)] + high * up);
    }
  } else {
    for (int i : row.landmarks) poly.push_back(landmarks[static_cast<std::size_t>(i)]);
  }
  if (std::abs(signedArea(poly)) < 0.01 * eyeDistance * eyeDistance) {
    return makeError(ErrorCode::Degenerate, std::string(toString(region)) +
                                                ": the landmarks give a polygon without area (degenerate landmarks)");
  }
  return poly;
}

namespace {

// Whether the edge from a to b crosses the ray from p towards +x (the even-odd rule's test; an edge's lower
// end counts, its upper end does not).
bool crossesRay(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  if ((a.y() > p.y()) == (b.y() > p.y())) return false;
  const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
  return p.x() < x;
}

}  // namespace

bool insidePolygon(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    if (crossesRay(polygon[i], polygon[j], p)) inside = !inside;
  }
  return inside;
}

PolygonBands::PolygonBands(std::span<const Eigen::Vector2d> polygon) : m_vertices(polygon.begin(), polygon.end()) {
  const std::size_t n = m_vertices.size();
  if (n == 0) return;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector2d& v : m_vertices) {
    lo = std::min(lo, v.y());
    hi = std::max(hi, v.y());
  }
  if (!(hi > lo) || !std::isfinite(hi - lo)) {
    m_bandStart.assign(2, 0);  // no area: nothing is inside (insidePolygon finds no crossing either)
    return;
  }
  const std::size_t bands = std::clamp<std::size_t>(2 * n, 1, 4096);
  m_lo = lo;
  m_hi = hi;
  m_bandHeight = (hi - lo) / static_cast<double>(bands);
  auto bandOf = [&](double y) {
    const double b = std::floor((y - m_lo) / m_bandHeight);
    return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(bands - 1)));
  };
  // Counting sort of (band, edge): first the counts, then the edges.
  std::vector<std::uint32_t> count(bands + 1, 0);
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double y0 = std::min(m_vertices[i].y(), m_vertices[j].y()),
                 y1 = std::max(m_vertices[i].y(), m_vertices[j].y());
    for (std::size_t b = bandOf(y0); b <= bandOf(y1); ++b) ++count[b + 1];
  }
  for (std::size_t b = 0; b < bands; ++b) count[b + 1] += count[b];
  m_bandStart = count;
  m_edges.resize(count[bands]);
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double y0 = std::min(m_vertices[i].y(), m_vertices[j].y()),
                 y1 = std::max(m_vertices[i].y(), m_vertices[j].y());
    for (std::size_t b = bandOf(y0); b <= bandOf(y1); ++b) m_edges[count[b]++] = static_cast<std::uint32_t>(i);
  }
}

bool PolygonBands::inside(const Eigen::Vector2d& p) const {
  const std::size_t n = m_vertices.size();
  if (n < 3 || m_bandStart.size() < 2) return false;
  const std::size_t bands = m_bandStart.size() - 1;
  // No edge spans a height outside [lo, hi) (nor a NaN): insidePolygon finds no crossing there either.
  if (!(p.y() >= m_lo) || !(p.y() < m_hi)) return false;
  const double band = std::floor((p.y() - m_lo) / m_bandHeight);
  const std::size_t b = static_cast<std::size_t>(std::clamp(band, 0.0, static_cast<double>(bands - 1)));
  bool in = false;
  for (std::uint32_t k = m_bandStart[b]; k < m_bandStart[b + 1]; ++k) {
    const std::size_t i = m_edges[k], j = i == 0 ? n - 1 : i - 1;
    if (crossesRay(m_vertices[i], m_vertices[j], p)) in = !in;
  }
  return in;
}

namespace {

using detail::cubeKey;

/// Each region's pieces (its points' cubes of params.islandCube, joined to their 26 neighbours); the
/// points of the pieces smaller than params.smallestIsland times the largest lose their label. Returns
/// how many did.
std::size_t dropIslands(std::span<const SurfacePoint> points, std::vector<FaceRegion>& labels,
                        std::array<std::size_t, 8>& counts, const SegmentationParams& params) {
  std::array<std::vector<std::size_t>, 8> members;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != FaceRegion::None) members[static_cast<std::size_t>(labels[i])].push_back(i);
  }
  std::size_t dropped = 0;
  for (const std::vector<std::size_t>& in : members) {
    if (in.empty()) continue;
    std::unordered_map<std::int64_t, int> cubes;
    std::vector<int> cubeOf(in.size());
    std::vector<Eigen::Vector3i> cells;
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Eigen::Vector3i c = (points[in[k]].x.cast<double>() / params.islandCube).array().floor().cast<int>();
      const auto [it, fresh] = cubes.try_emplace(cubeKey(c), static_cast<int>(cells.size()));
      if (fresh) cells.push_back(c);
      cubeOf[k] = it->second;
    }
    // Union-find over the cubes.
    std::vector<int> parent(cells.size());
    for (std::size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<int>(c);
    auto root = [&](int c) {
      while (parent[static_cast<std::size_t>(c)] != c) {
        const int up = parent[static_cast<std::size_t>(c)];
        parent[static_cast<std::size_t>(c)] = parent[static_cast<std::size_t>(up)];
        c = up;
      }
      return c;
    };
    for (std::size_t c = 0; c < cells.size(); ++c) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = cubes.find(cubeKey(cells[c] + Eigen::Vector3i(dx, dy, dz)));
            if (it == cubes.end()) continue;
            const int a = root(static_cast<int>(c)), b = root(it->second);
            if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
          }
        }
      }
    }
    std::vector<std::size_t> size(cells.size(), 0);
    for (std::size_t k = 0; k < in.size(); ++k) ++size[static_cast<std::size_t>(root(cubeOf[k]))];
    const std::size_t largest = *std::max_element(size.begin(), size.end());
    for (std::size_t k = 0; k < in.size(); ++k) {
      const double piece = static_cast<double>(size[static_cast<std::size_t>(root(cubeOf[k]))]);
      if (piece >= params.smallestIsland * static_cast<double>(largest)) continue;
      --counts[static_cast<std::size_t>(labels[in[k]])];
      labels[in[k]] = FaceRegion::None;
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace

Expected<SegmentationResult> segmentFace(std::span<const SurfacePoint> points, const Landmarks2d& landmarks,
                                         const FrontalView& view, const SegmentationParams& params) {
  const CameraIntrinsics& K = view.intrinsics;
  if (!K.valid()) return makeError(ErrorCode::InvalidArgument, "segmentation: invalid camera intrinsics");
  if (params.depthCell < 1 || !(params.depthTolerance >= 0)) {
    return makeError(ErrorCode::InvalidArgument, "segmentation: depth cell must be >= 1 px and tolerance >= 0");
  }
  if (!(params.maxViewAngle > 0 && params.maxViewAngle <= 0.5 * 3.14159265358979323846)) {
    return makeError(ErrorCode::InvalidArgument, "segmentation: the largest view angle must be in (0, 90] deg");
  }
  if (!(params.viewAngleRadius == 0 || (params.viewAngleRadius >= 0.0005 && params.viewAngleRadius <= 0.05))) {
    return makeError(ErrorCode::InvalidArgument, "segmentation: the view angle radius must be 0 or 0.5 to 50 mm");
  }
  if (!(params.smallestIsland >= 0 && params.smallestIsland <= 1) ||
      !(params.islandCube >= 0.0005 && params.islandCube <= 0.05)) {
    return makeError(ErrorCode::InvalidArgument,
                     "segmentation: the smallest island must be 0 to 1 of a region, its cube 0.5 to 50 mm");
  }
  const double minCosine = std::cos(params.maxViewAngle);
  SegmentationResult out;
  out.labels.assign(points.size(), FaceRegion::None);

  std::array<std::optional<PreparedPolygon>, 8> polygons;
  int built = 0;
  for (FaceRegion r : kFaceRegions) {
    const auto i = static_cast<std::size_t>(r);
    auto poly = faceRegionPolygon(r, landmarks, params.regions);
    if (!poly) {
      out.regionErrors[i] = poly.error();
      continue;
    }
    PreparedPolygon p;
    p.vertices = std::move(*poly);
    p.lo = p.hi = p.vertices.front();
    for (const Eigen::Vector2d& v : p.vertices) {
      p.lo = p.lo.cwiseMin(v);
      p.hi = p.hi.cwiseMax(v);
    }
    out.polygons[i] = p.vertices;
    polygons[i] = std::move(p);
    ++built;
  }
  if (built == 0) return makeError(ErrorCode::Degenerate, "segmentation: no region polygon could be built");

  // Project every point into the frontal view (eq. 4) and build a coarse z-buffer from the cloud itself.
  const Pose T_C_W = view.T_W_C.inverse();
  const Eigen::Vector3d camera = view.T_W_C.translation();
  const int cell = params.depthCell;
  const int gw = K.width / cell + 1, gh = K.height / cell + 1;
  std::vector<float> zbuf(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh),
                          std::numeric_limits<float>::infinity());
  std::vector<Eigen::Vector2d> uv(points.size());
  std::vector<float> depth(points.size(), -1.0f);
  std::vector<int> cellOf(points.size(), -1);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x = points[i].x.cast<double>();
    if (!x.allFinite()) continue;
    ++finite;
    const Eigen::Vector3d c = T_C_W * x;
    if (c.z() <= 1e-6) continue;
    uv[i] = K.project(c);
    if (uv[i].x() < 0 || uv[i].y() < 0 || uv[i].x() >= K.width || uv[i].y() >= K.height) continue;
    const int gi = static_cast<int>(uv[i].y()) / cell * gw + static_cast<int>(uv[i].x()) / cell;
    cellOf[i] = gi;
    depth[i] = static_cast<float>(c.z());
    zbuf[static_cast<std::size_t>(gi)] = std::min(zbuf[static_cast<std::size_t>(gi)], depth[i]);
  }
  if (finite == 0) return makeError(ErrorCode::Degenerate, "segmentation: the cloud has no finite point");

  // The cosine of the view angle per point (none without a normal), and whether it is visible: facing the
  // camera and not behind the nearest surface of its cell by more than the tolerance plus the depth its own
  // surface spans across the cell (footprint x tan of the angle between its normal and the view ray), so
  // that skin at a grazing angle is not hidden by itself.
  std::vector<float> cosine(points.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<std::uint8_t> visible(points.size(), 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(points.size()); ++si) {
    const auto i = static_cast<std::size_t>(si);
    if (cellOf[i] < 0) continue;
    const SurfacePoint& p = points[i];
    double tolerance = params.depthTolerance;
    bool facing = true;
    if (p.n.allFinite() && p.n.squaredNorm() > 0.25f) {
      const Eigen::Vector3d ray = (camera - p.x.cast<double>()).normalized();
      const double c = p.n.cast<double>().normalized().dot(ray);
      cosine[i] = static_cast<float>(c);
      facing = c > 0;
      const double footprint = cell * depth[i] / K.fx;
      tolerance += footprint * std::min(20.0, std::sqrt(std::max(0.0, 1 - c * c)) / std::max(c, 1e-3));
    }
    visible[i] = facing && depth[i] <= zbuf[static_cast<std::size_t>(cellOf[i])] + static_cast<float>(tolerance);
  }
  // Near the largest view angle (within 15 degrees of it), the view angle's cosine averaged over the
  // visible points near each point in 3D (the 2 x 2 x 2 cubes of viewAngleRadius nearest it): the skin
  // around it, whatever the view makes of it (at a grazing angle the view packs the skin into few pixels,
  // so a window of the image would weigh the grazing side far more than its share of the skin).
  std::vector<float> judged = cosine;
  if (params.viewAngleRadius > 0) {
    const double band = 15.0 * std::numbers::pi / 180.0;
    const double cosNear = std::cos(std::max(0.0, params.maxViewAngle - band));
    const double cosFar = std::cos(std::min(0.5 * std::numbers::pi, params.maxViewAngle + band));
    const double h = params.viewAngleRadius;
    std::vector<std::size_t> near;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (visible[i] && std::isfinite(cosine[i]) && cosine[i] <= cosNear && cosine[i] >= cosFar - 1e-6)
        near.push_back(i);
    }
    std::unordered_map<std::int64_t, std::pair<double, int>> cubes;
    cubes.reserve(near.size());
    for (const std::size_t i : near) {
      auto& [sum, n] = cubes[cubeKey((points[i].x.cast<double>() / h).array().floor().cast<int>())];
      sum += cosine[i];
      ++n;
    }
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(near.size()); ++k) {
      const std::size_t i = near[static_cast<std::size_t>(k)];
      // The cubes whose corners lie within half a cube of the point: the block centred nearest it.
      const Eigen::Vector3i first = (points[i].x.cast<double>() / h).array().round().cast<int>() - 1;
      double sum = 0;
      int n = 0;
      for (int dx = 0; dx <= 1; ++dx) {
        for (int dy = 0; dy <= 1; ++dy) {
          for (int dz = 0; dz <= 1; ++dz) {
            const auto it = cubes.find(cubeKey(first + Eigen::Vector3i(dx, dy, dz)));
            if (it == cubes.end()) continue;
            sum += it->second.first;
            n += it->second.second;
          }
        }
      }
      if (n > 0) judged[i] = static_cast<float>(sum / n);
    }
  }

  std::array<std::size_t, 8> counts{};
  std::size_t hidden = 0, edgeOn = 0;
#pragma omp parallel
  {
    std::array<std::size_t, 8> local{};
    std::size_t localHidden = 0, localEdgeOn = 0;
#pragma omp for schedule(static)
    for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(points.size()); ++si) {
      const auto i = static_cast<std::size_t>(si);
      if (cellOf[i] < 0) continue;
      // Seen edge-on: the view angle (averaged around the point) beyond the largest.
      bool edge = false;
      if (visible[i] && std::isfinite(cosine[i])) {
        edge = judged[i] < minCosine;
      }
      if (!visible[i] || edge) {
        ++localHidden;
        if (visible[i]) ++localEdgeOn;
        continue;
      }
      for (FaceRegion r : kFaceRegions) {
        const auto& poly = polygons[static_cast<std::size_t>(r)];
        if (!poly) continue;
        const Eigen::Vector2d& q = uv[i];
        if (q.x() < poly->lo.x() || q.y() < poly->lo.y() || q.x() > poly->hi.x() || q.y() > poly->hi.y()) continue;
        if (insidePolygon(poly->vertices, q)) {
          out.labels[i] = r;
          ++local[static_cast<std::size_t>(r)];
          break;
        }
      }
    }
#pragma omp critical
    {
      for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += local[k];
      hidden += localHidden;
      edgeOn += localEdgeOn;
    }
  }
  if (params.smallestIsland > 0) out.islands = dropIslands(points, out.labels, counts, params);
  out.counts = counts;
  out.hidden = hidden;
  out.edgeOn = edgeOn;
  for (FaceRegion r : kFaceRegions) {
    const auto i = static_cast<std::size_t>(r);
    if (!out.regionErrors[i] && counts[i] == 0) {
      out.regionErrors[i] =
          Error{ErrorCode::NotFound, std::string(toString(r)) + ": no visible point of the cloud falls in this region"};
    }
  }
  return out;
}

}  // namespace skinlaser
