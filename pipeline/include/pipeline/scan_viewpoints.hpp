#pragma once
// The scan's viewpoints around the face (paper section III-A): the camera C at distance d_min from the face
// origin F, looking at it, turned by multiples of phi about F's x axis (latitudinal) or y axis
// (longitudinal):
//   longitudinal  T_F_v = [R_y(phi_i) | (-d_min sin phi_i, 0, -d_min cos phi_i)]
//   latitudinal   T_F_v = [R_x(phi_i) | (0,  d_min sin phi_i, -d_min cos phi_i)]
//   T_B_v = T_B_F T_F_v.
// (The paper prints the longitudinal z as -d_min; with cos, as in the latitudinal one, the viewpoints lie on
// the circle the paper describes and every camera is d_min from the face.) The camera's own frame is
// T_B_C = T_B_v R_z(180 deg): F's x and y point against the x and y of the camera that saw the face, so this
// keeps every image upright. The flange pose is T_B_E = T_B_C T_E_C^-1; each is checked for the UR5's reach,
// joint limits and singularities (unreachable ones are reported and skipped). The frontal view (phi = 0)
// is first, then +-phi longitudinal, +-phi latitudinal, +-2 phi longitudinal, ... up to `count`; the others
// are visited in the order that keeps the arm's travel (the sum over moves of the largest joint change)
// shortest.
#include <optional>
#include <string>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser {

enum class ViewpointKind { Frontal, Longitudinal, Latitudinal };
const char* toString(ViewpointKind kind);  ///< "frontal", "longitudinal", "latitudinal"

struct ViewpointParams {
  int count = 7;                                         ///< N_v, the frontal one included
  double angle = 20.0 * 3.14159265358979323846 / 180.0;  ///< rad, phi
  double distance = 0.40;                                ///< m, d_min
  Pose T_E_C = Pose::Identity();                         ///< hand-eye calibration
  Joints seed{};  ///< the arm's joints now (the frontal view's branch is chosen near it)
  JointLimits limits;
};

struct Viewpoint {
  ViewpointKind kind = ViewpointKind::Frontal;
  double angle = 0;  ///< rad, phi_i (signed)
  Pose T_F_C = Pose::Identity();
  Pose T_B_C = Pose::Identity();
  Pose T_B_E = Pose::Identity();
  std::optional<Joints> joints;  ///< when reachable
  std::string unreachable;       ///< why not, otherwise
};

struct ViewpointPlan {
  std::vector<Viewpoint> visit;    ///< reachable, in visiting order (frontal first)
  std::vector<Viewpoint> skipped;  ///< unreachable, with the reason
  double travel = 0;               ///< rad, sum over the moves of the largest joint change (from the seed)
};

/// Errors: count < 1, angle not in (0, 90 deg) or the largest multiple reaching 90 deg, distance <= 0,
/// the frontal viewpoint unreachable (the scan needs it: the face is re-detected there).
Expected<ViewpointPlan> planViewpoints(const Pose& T_B_F, const ViewpointParams& params);

}  // namespace skinlaser
