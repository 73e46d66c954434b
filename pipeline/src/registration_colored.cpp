// Colored ICP (Park, Zhou and Koltun 2017) on Eigen and the project's k-d tree (registration.hpp).
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "pipeline/cloud_filters.hpp"
#include "registration_detail.hpp"

namespace skinlaser {

namespace {

struct Level {
  std::vector<Eigen::Vector3d> x, n;
  std::vector<double> c;                  ///< intensity in [0, 1]
  std::vector<Eigen::Vector3d> gradient;  ///< target only: d_p in the tangent plane
  std::vector<std::uint8_t> hasGradient;
};

double intensity(const Rgb& c) {
  return (double(c[0]) + c[1] + c[2]) / (3.0 * 255.0);
}

/// A level's cloud: voxel-downsampled; the target also gets normals (from twice the voxel radius) for the
/// geometric term and the colour gradients. The source needs neither.
Expected<Level> prepare(const Cloud& cloud, double voxel, const std::vector<Eigen::Vector3d>* viewpoints) {
  auto down = voxelDownsample(cloud, voxel);
  if (!down) return tl::unexpected(down.error());
  Level l;
  if (!viewpoints) {
    for (const SurfacePoint& p : down->points) {
      if (!p.x.allFinite()) continue;
      l.x.push_back(p.x.cast<double>());
      l.c.push_back(intensity(p.c));
    }
    return l;
  }
  auto normals = estimateNormals(*down, *viewpoints, {2 * voxel, 3});
  if (!normals) return tl::unexpected(normals.error());
  for (const SurfacePoint& p : normals->points) {
    l.x.push_back(p.x.cast<double>());
    l.n.push_back(p.n.cast<double>().normalized());
    l.c.push_back(intensity(p.c));
  }
  return l;
}

/// d_p: least squares of C(q) - C(p) = d . (q' - p) over the neighbours q (q' projected onto p's tangent
/// plane), with d . n_p = 0 as one more (heavily weighted) equation, as Open3D does.
void fitGradients(Level& t, const PointIndex& index, double radius, int minNeighbours) {
  t.gradient.assign(t.x.size(), Eigen::Vector3d::Zero());
  t.hasGradient.assign(t.x.size(), 0);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(t.x.size()); ++si) {
    const auto i = static_cast<std::size_t>(si);
    const auto nn = index.withinRadius(t.x[i], radius);
    if (static_cast<int>(nn.size()) - 1 < minNeighbours) continue;
    const Eigen::Vector3d& p = t.x[i];
    const Eigen::Vector3d& np = t.n[i];
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const Neighbor& q : nn) {
      if (q.index == i) continue;
      const Eigen::Vector3d d = t.x[q.index] - p;
      const Eigen::Vector3d proj = d - d.dot(np) * np;
      A += proj * proj.transpose();
      b += proj * (t.c[q.index] - t.c[i]);
    }
    const double w = static_cast<double>(nn.size() - 1);
    A += w * np * np.transpose();  // d . n = 0
    const Eigen::Vector3d g = A.ldlt().solve(b);
    if (g.allFinite()) {
      t.gradient[i] = g;
      t.hasGradient[i] = 1;
    }
  }
}

Pose twistToPose(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d R =
      angle > 1e-12 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  return makePose(R, xi.tail<3>());
}

}  // namespace

Expected<RegistrationResult> coloredIcp(const Cloud& source, const Cloud& target, const Pose& initial,
                                        const ColoredIcpParams& params) {
  if (!source.hasColors || !target.hasColors) {
    return makeError(ErrorCode::InvalidArgument, "colored ICP: both clouds need colours");
  }
  if (params.levels.empty() || !(params.lambdaGeometric >= 0 && params.lambdaGeometric <= 1)) {
    return makeError(ErrorCode::InvalidArgument, "colored ICP: no level, or lambda outside [0, 1]");
  }
  // Normals of the downsampled clouds face the cameras: the origin of the target's and the source's
  // frames is unknown here, so they face the side the input normals (if any) or the +z of B face.
  auto facing = [](const Cloud& c) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const SurfacePoint& p : c.points) {
      if (!p.x.allFinite()) continue;
      centroid += p.x.cast<double>();
      if (c.hasNormals && p.n.allFinite()) mean += p.n.cast<double>();
      ++n;
    }
    if (n) centroid /= double(n);
    const Eigen::Vector3d dir = mean.norm() > 1e-9 ? Eigen::Vector3d(mean.normalized()) : Eigen::Vector3d::UnitZ();
    return std::vector<Eigen::Vector3d>{centroid + 10.0 * dir};
  };
  const std::vector<Eigen::Vector3d> targetView = facing(target);
  Pose T = initial;
  RegistrationResult result;
  for (const ColoredIcpLevel& level : params.levels) {
    if (!(level.voxel > 0) || level.maxIterations < 1) {
      return makeError(ErrorCode::InvalidArgument, "colored ICP: a level's voxel or iterations are not positive");
    }
    auto src = prepare(source, level.voxel, nullptr);
    if (!src) return tl::unexpected(src.error());
    auto tgt = prepare(target, level.voxel, &targetView);
    if (!tgt) return tl::unexpected(tgt.error());
    const double distance = 1.5 * level.voxel;
    const PointIndex index(tgt->x);
    fitGradients(*tgt, index, 2 * level.voxel, params.minGradientNeighbours);
    // One pass over the correspondences at T gives both the figures (fitness, rmse) and the normal
    // equations of the next step, as Open3D's loop uses them.
    struct Pass {
      RegistrationResult figures;
      Eigen::Matrix<double, 6, 6> JTJ = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> JTr = Eigen::Matrix<double, 6, 1>::Zero();
    };
    auto pass = [&](const Pose& at) {
      Pass out;
      double sum2 = 0;
      std::size_t used = 0;
#pragma omp parallel
      {
        Eigen::Matrix<double, 6, 6> localJTJ = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> localJTr = Eigen::Matrix<double, 6, 1>::Zero();
        std::size_t localUsed = 0;
        double localSum2 = 0;
#pragma omp for schedule(static)
        for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(src->x.size()); ++si) {
          const auto i = static_cast<std::size_t>(si);
          const Eigen::Vector3d s = at * src->x[i];
          const auto nn = index.nearestPoint(s);
          if (!nn || nn->distance2 > distance * distance) continue;
          const std::size_t j = nn->index;
          const Eigen::Vector3d& p = tgt->x[j];
          const Eigen::Vector3d& np = tgt->n[j];
          Eigen::Matrix<double, 6, 1> J;
          J << s.cross(np), np;
          const double rG = (s - p).dot(np);
          localJTJ += params.lambdaGeometric * J * J.transpose();
          localJTr += params.lambdaGeometric * J * rG;
          if (tgt->hasGradient[j] && params.lambdaGeometric < 1) {
            const Eigen::Vector3d& d = tgt->gradient[j];
            // C_p(s) = C(p) + d . (s' - p) with s' = s projected onto p's tangent plane; d . n = 0 so d . s' = d . s.
            const double rC = tgt->c[j] + d.dot(s - p) - src->c[i];
            Eigen::Matrix<double, 6, 1> Jc;
            Jc << s.cross(d), d;
            localJTJ += (1 - params.lambdaGeometric) * Jc * Jc.transpose();
            localJTr += (1 - params.lambdaGeometric) * Jc * rC;
          }
          localSum2 += nn->distance2;
          ++localUsed;
        }
#pragma omp critical
        {
          out.JTJ += localJTJ;
          out.JTr += localJTr;
          used += localUsed;
          sum2 += localSum2;
        }
      }
      out.figures.T = at;
      out.figures.correspondences = used;
      out.figures.fitness = src->x.empty() ? 0.0 : double(used) / double(src->x.size());
      out.figures.rmse = used ? std::sqrt(sum2 / double(used)) : 0.0;
      return out;
    };
    Pass last = pass(T);
    if (last.figures.correspondences < 10) {
      return makeError(ErrorCode::Degenerate, "colored ICP: " + std::to_string(last.figures.correspondences) +
                                                  " correspondences at the " + std::to_string(level.voxel * 1e3) +
                                                  " mm level (the views barely overlap)");
    }
    for (int it = 0; it < level.maxIterations; ++it) {
      const Eigen::Matrix<double, 6, 1> xi = last.JTJ.ldlt().solve(-last.JTr);
      if (!xi.allFinite()) break;
      const Pose next = twistToPose(xi) * T;
      Pass now = pass(next);
      if (now.figures.correspondences < 10) break;
      T = next;
      result.iterations += 1;
      // Open3D's rule: the change of fitness and of rmse (not relative, despite the names).
      const bool converged = std::abs(now.figures.fitness - last.figures.fitness) < params.relativeFitness &&
                             std::abs(now.figures.rmse - last.figures.rmse) < params.relativeRmse;
      last = std::move(now);
      if (converged) break;
    }
    const int iterations = result.iterations;
    result = last.figures;
    result.iterations = iterations;
  }
  result.T = T;
  return result;
}

}  // namespace skinlaser
