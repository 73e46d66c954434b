#include "pipeline/scan_viewpoints.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace skinlaser {

namespace {

double largestJointChange(const Joints& a, const Joints& b) {
  double m = 0;
  for (std::size_t j = 0; j < 6; ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}

Pose viewpointInFace(ViewpointKind kind, double phi, double d) {
  if (kind == ViewpointKind::Latitudinal) {
    return makePose(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                    {0, d * std::sin(phi), -d * std::cos(phi)});
  }
  return makePose(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                  {-d * std::sin(phi), 0, -d * std::cos(phi)});
}

}  // namespace

const char* toString(ViewpointKind kind) {
  switch (kind) {
    case ViewpointKind::Frontal:
      return "frontal";
    case ViewpointKind::Longitudinal:
      return "longitudinal";
    case ViewpointKind::Latitudinal:
      return "latitudinal";
  }
  return "?";
}

Expected<ViewpointPlan> planViewpoints(const Pose& T_B_F, const ViewpointParams& params) {
  if (params.count < 1) return makeError(ErrorCode::InvalidArgument, "viewpoints: at least one (the frontal) needed");
  if (!(params.distance > 0)) return makeError(ErrorCode::InvalidArgument, "viewpoints: the distance must be > 0");
  const int multiples = (params.count - 1 + 3) / 4;  // +-k phi longitudinal and latitudinal per k
  if (!(params.angle > 0) || multiples * params.angle >= std::numbers::pi / 2) {
    return makeError(ErrorCode::InvalidArgument, "viewpoints: " + std::to_string(params.count) + " views at " +
                                                     std::to_string(params.angle * 180 / std::numbers::pi) +
                                                     " deg steps would turn the camera 90 deg or more from the face");
  }
  if (!T_B_F.matrix().allFinite()) return makeError(ErrorCode::InvalidArgument, "viewpoints: face pose not finite");

  std::vector<Viewpoint> all;
  all.push_back({ViewpointKind::Frontal, 0.0});
  for (int k = 1; static_cast<int>(all.size()) < params.count; ++k) {
    for (const ViewpointKind kind : {ViewpointKind::Longitudinal, ViewpointKind::Latitudinal}) {
      for (const double sign : {1.0, -1.0}) {
        if (static_cast<int>(all.size()) < params.count) all.push_back({kind, sign * k * params.angle});
      }
    }
  }
  const Eigen::Matrix3d upright = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Pose T_C_E = params.T_E_C.inverse();
  ViewpointPlan plan;
  Joints frontal = params.seed;
  for (std::size_t i = 0; i < all.size(); ++i) {
    Viewpoint& v = all[i];
    v.T_F_C = viewpointInFace(v.kind, v.angle, params.distance) * makePose(upright, Eigen::Vector3d::Zero());
    v.T_B_C = T_B_F * v.T_F_C;
    v.T_B_E = v.T_B_C * T_C_E;
    // The frontal view on the branch nearest the arm's joints now, the others nearest the frontal's.
    auto q = findReachable(v.T_B_E, i == 0 ? params.seed : frontal, params.limits);
    if (q) {
      v.joints = *q;
      if (i == 0) frontal = *q;
    } else {
      v.unreachable = q.error().message;
      if (i == 0) {
        return makeError(ErrorCode::Unreachable, "viewpoints: the frontal viewpoint " +
                                                     std::to_string(params.distance * 1e3) +
                                                     " mm in front of the face is out of the arm's reach (" +
                                                     q.error().message + "): seat the patient nearer the robot");
      }
    }
  }
  std::vector<std::size_t> rest;
  for (std::size_t i = 1; i < all.size(); ++i) {
    if (all[i].joints) {
      rest.push_back(i);
    } else {
      plan.skipped.push_back(all[i]);
    }
  }
  // Visiting order of the others: every order for up to 8 of them, otherwise nearest next.
  auto cost = [&](const std::vector<std::size_t>& order) {
    double c = largestJointChange(params.seed, *all[0].joints);
    const Joints* last = &*all[0].joints;
    for (std::size_t i : order) {
      c += largestJointChange(*last, *all[i].joints);
      last = &*all[i].joints;
    }
    return c;
  };
  std::vector<std::size_t> best = rest;
  if (rest.size() <= 8) {
    std::vector<std::size_t> order = rest;
    double bestCost = cost(order);
    while (std::next_permutation(order.begin(), order.end())) {
      if (const double c = cost(order); c < bestCost - 1e-12) {
        bestCost = c;
        best = order;
      }
    }
  } else {
    best.clear();
    std::vector<std::size_t> left = rest;
    const Joints* last = &*all[0].joints;
    while (!left.empty()) {
      auto next = std::min_element(left.begin(), left.end(), [&](std::size_t a, std::size_t b) {
        return largestJointChange(*last, *all[a].joints) < largestJointChange(*last, *all[b].joints);
      });
      best.push_back(*next);
      last = &*all[*next].joints;
      left.erase(next);
    }
  }
  plan.visit.push_back(all[0]);
  for (std::size_t i : best) plan.visit.push_back(all[i]);
  plan.travel = cost(best);
  return plan;
}

}  // namespace skinlaser
