// Point-to-plane ICP: PCL's IterativeClosestPointWithNormals (one of the few translation units with PCL).
#include <pcl/point_types.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/icp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "pcl_convert.hpp"
#include "registration_detail.hpp"

namespace skinlaser {

namespace {

using detail::PclCloud;
using detail::PclPoint;
using detail::toPcl;

/// PCL's correspondence step (the nearest target point within the distance) on the project's k-d tree,
/// built once for the whole registration. PCL's own tree (FLANN) opens an OpenMP region per query, which
/// on a 2-core machine cost several times the search.
class IndexedCorrespondences : public pcl::registration::CorrespondenceEstimation<PclPoint, PclPoint, double> {
 public:
  explicit IndexedCorrespondences(std::shared_ptr<const PointIndex> target) : m_target(std::move(target)) {
    corr_name_ = "IndexedCorrespondences";
  }
  void determineCorrespondences(pcl::Correspondences& out, double maxDistance) override {
    out.clear();
    if (!pcl::PCLBase<PclPoint>::initCompute()) return;
    const double max2 = maxDistance * maxDistance;
    out.reserve(indices_->size());
    for (const auto i : *indices_) {
      const PclPoint& p = (*input_)[static_cast<std::size_t>(i)];
      const auto nn = m_target->nearestPoint(Eigen::Vector3d(p.x, p.y, p.z));
      if (nn && nn->distance2 <= max2)
        out.emplace_back(i, static_cast<int>(nn->index), static_cast<float>(nn->distance2));
    }
    deinitCompute();
  }
  void determineReciprocalCorrespondences(pcl::Correspondences& out, double maxDistance) override {
    determineCorrespondences(out, maxDistance);  // not used: the registration asks for one-way ones
  }
  pcl::registration::CorrespondenceEstimationBase<PclPoint, PclPoint, double>::Ptr clone() const override {
    return std::make_shared<IndexedCorrespondences>(*this);
  }

 private:
  std::shared_ptr<const PointIndex> m_target;
};

}  // namespace

RegistrationResult evaluateRegistration(const std::vector<Eigen::Vector3d>& source, const PointIndex& target,
                                        const Pose& T, double distance) {
  RegistrationResult r;
  r.T = T;
  double sum = 0;
  std::size_t n = 0;
  for (const Eigen::Vector3d& s : source) {
    const auto nn = target.nearestPoint(T * s);
    if (!nn || nn->distance2 > distance * distance) continue;
    sum += nn->distance2;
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
  const auto targetIndex = std::make_shared<const PointIndex>(tgtPoints);
  const RegistrationResult start = evaluateRegistration(srcPoints, *targetIndex, initial, params.maxCorrespondence);
  if (start.correspondences < 10) {
    return makeError(ErrorCode::Degenerate, "point-to-plane ICP: " + std::to_string(start.correspondences) +
                                                " correspondences within " +
                                                std::to_string(params.maxCorrespondence * 1e3) +
                                                " mm at the start (the views do not overlap where the robot says)");
  }
  // PCL's loop. Its stopping rule is the relative change of the MSE (align() takes it from the Euclidean
  // fitness epsilon); Open3D stops when the rmse changes by less than criteria.relativeRmse (an absolute
  // change, despite the name): at the starting rmse that is a relative MSE change of 2 drmse / rmse.
  pcl::IterativeClosestPointWithNormals<PclPoint, PclPoint, double> icp;
  icp.setInputSource(src);
  icp.setInputTarget(tgt);
  icp.setCorrespondenceEstimation(std::make_shared<IndexedCorrespondences>(targetIndex));
  icp.setMaxCorrespondenceDistance(params.maxCorrespondence);
  icp.setMaximumIterations(params.criteria.maxIterations);
  icp.setTransformationEpsilon(0.0);
  icp.setEuclideanFitnessEpsilon(2.0 * params.criteria.relativeRmse / std::max(start.rmse, 1e-4));
  icp.setUseSymmetricObjective(false);
  icp.setUseReciprocalCorrespondences(false);
  PclCloud aligned;
  icp.align(aligned, initial.matrix());
  Pose T;
  T.matrix() = icp.getFinalTransformation();
  if (!T.matrix().allFinite())
    return makeError(ErrorCode::Degenerate, "point-to-plane ICP: the solution is not finite");
  RegistrationResult out = evaluateRegistration(srcPoints, *targetIndex, T, params.maxCorrespondence);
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
