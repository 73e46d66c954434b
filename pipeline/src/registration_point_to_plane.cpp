// Point-to-plane ICP: PCL's IterativeClosestPointWithNormals (one of the few translation units with PCL).
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "pcl_convert.hpp"
#include "registration_detail.hpp"

namespace skinlaser {

namespace {

using detail::PclCloud;
using detail::PclPoint;
using detail::toPcl;

}  // namespace

RegistrationResult evaluateRegistration(const std::vector<Eigen::Vector3d>& source, const PointIndex& target,
                                        const Pose& T, double distance) {
  RegistrationResult r;
  r.T = T;
  double sum = 0;
  std::size_t n = 0;
  for (const Eigen::Vector3d& s : source) {
    const auto nn = target.nearest(T * s, 1);
    if (nn.empty() || nn[0].distance2 > distance * distance) continue;
    sum += nn[0].distance2;
    ++n;
  }
  r.correspondences = n;
  r.fitness = source.empty() ? 0.0 : double(n) / double(source.size());
  r.rmse = n ? std::sqrt(sum / double(n)) : 0.0;
  return r;
}

Expected<RegistrationResult> pointToPlaneIcp(const Cloud& source, const Cloud& target, const Pose& initial,
                                             const PointToPlaneParams& params) {
  if (!target.hasNormals) return makeError(ErrorCode::InvalidArgument, "point-to-plane ICP: the target has no normals");
  if (!(params.maxCorrespondence > 0) || params.criteria.maxIterations < 1) {
    return makeError(ErrorCode::InvalidArgument, "point-to-plane ICP: invalid distance or iteration count");
  }
  PclCloud::Ptr src = toPcl(source), tgt = toPcl(target);
  if (src->empty() || tgt->empty()) return makeError(ErrorCode::Degenerate, "point-to-plane ICP: an empty cloud");
  std::vector<Eigen::Vector3d> srcPoints, tgtPoints;
  for (const PclPoint& p : *src) srcPoints.emplace_back(p.x, p.y, p.z);
  for (const PclPoint& p : *tgt) tgtPoints.emplace_back(p.x, p.y, p.z);
  const PointIndex targetIndex(tgtPoints);
  const RegistrationResult start = evaluateRegistration(srcPoints, targetIndex, initial, params.maxCorrespondence);
  if (start.correspondences < 10) {
    return makeError(ErrorCode::Degenerate, "point-to-plane ICP: " + std::to_string(start.correspondences) +
                                                " correspondences within " +
                                                std::to_string(params.maxCorrespondence * 1e3) +
                                                " mm at the start (the views do not overlap where the robot says)");
  }
  // PCL's loop; its relative-MSE criterion is Open3D's relative rmse change, squared.
  pcl::IterativeClosestPointWithNormals<PclPoint, PclPoint, double> icp;
  icp.setInputSource(src);
  icp.setInputTarget(tgt);
  icp.setMaxCorrespondenceDistance(params.maxCorrespondence);
  icp.setMaximumIterations(params.criteria.maxIterations);
  icp.setTransformationEpsilon(0.0);
  icp.setEuclideanFitnessEpsilon(0.0);
  icp.getConvergeCriteria()->setRelativeMSE(params.criteria.relativeRmse * params.criteria.relativeRmse);
  icp.setUseSymmetricObjective(false);
  icp.setUseReciprocalCorrespondences(false);
  PclCloud aligned;
  icp.align(aligned, initial.matrix());
  Pose T;
  T.matrix() = icp.getFinalTransformation();
  if (!T.matrix().allFinite())
    return makeError(ErrorCode::Degenerate, "point-to-plane ICP: the solution is not finite");
  RegistrationResult out = evaluateRegistration(srcPoints, targetIndex, T, params.maxCorrespondence);
  out.iterations = icp.nr_iterations_;
  return out;
}

Expected<void> checkRegistration(const RegistrationResult& result, const Pose& initial, const Eigen::Vector3d& pivot,
                                 const RegistrationGuard& guard) {
  const Pose correction = result.T * initial.inverse();
  const double t = (correction * pivot - pivot).norm();
  const double a = Eigen::AngleAxisd(correction.linear()).angle();
  if (t > guard.maxTranslation || a > guard.maxRotation) {
    return makeError(ErrorCode::Degenerate,
                     "registration moved the view " + std::to_string(t * 1e3) + " mm (at its centre) and " +
                         std::to_string(a * 180 / 3.14159265358979323846) + " deg from the robot's pose (bounds " +
                         std::to_string(guard.maxTranslation * 1e3) + " mm, " +
                         std::to_string(guard.maxRotation * 180 / 3.14159265358979323846) +
                         " deg): diverged, the robot's pose is kept");
  }
  if (result.fitness < guard.minFitness) {
    return makeError(ErrorCode::Degenerate, "registration overlap too small (fitness " +
                                                std::to_string(result.fitness) + " < " +
                                                std::to_string(guard.minFitness) + "): the robot's pose is kept");
  }
  return {};
}

}  // namespace skinlaser
