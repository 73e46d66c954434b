// plan.json keeps what the treatment needs: each shot's flange pose and, through the laser's focal frame
// in the flange (`laser_tcp`), its focal pose T_B_L.
#include "pipeline/plan_json.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

using namespace skinlaser;

namespace {

/// Two shots whose focal frames are turned differently (a tilt, a roll about the beam), flanges behind
/// them through T_E_L; an unreachable shot between them.
ShotPlan twoShotPlan(const Pose& T_E_L) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "forehead";
  r.region = FaceRegion::Forehead;
  for (int k = 0; k < 3; ++k) {
    PlannedShot s;
    s.position = Eigen::Vector3d(0.45 + 0.004 * k, 0.1, 0.3);
    s.normal = -Eigen::Vector3d::UnitX();
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    s.pose.T_B_L = makePose(R, s.position);
    s.pose.T_B_E = s.pose.T_B_L * T_E_L.inverse();
    s.pose.ur = toUrPose(s.pose.T_B_E);
    if (k != 1) s.joints = Joints{0.1 * k, -1.5, 1.2, -1.2, -1.5, 0.2};
    if (k == 1) s.unreachable = "wrist singularity";
    r.shots.push_back(s);
  }
  plan.regions.push_back(r);
  return plan;
}

}  // namespace

TEST(PlanJson, TheLaserFocalFrameComesBackWithEveryShotsFocalPose) {
  const Pose T_E_L =
      makePose(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(), {0.01, -0.02, 0.175});
  const ShotPlan plan = twoShotPlan(T_E_L);
  const std::string path = (std::filesystem::temp_directory_path() / "skinlaser_laser_tcp_plan.json").string();
  ASSERT_TRUE(writePlanJson(path, plan, PlanJsonInfo{}));
  auto back = readPlanJson(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->T_E_L);
  EXPECT_LT((back->T_E_L->matrix() - T_E_L.matrix()).norm(), 1e-12);
  const std::vector<PlannedShot>& shots = back->plan.regions.at(0).shots;
  ASSERT_EQ(shots.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LT((shots[k].pose.T_B_L.matrix() - plan.regions[0].shots[k].pose.T_B_L.matrix()).norm(), 1e-12) << k;
    // The focus on the shot's position, its z axis into the skin.
    EXPECT_LT((shots[k].pose.T_B_L.translation() - shots[k].position).norm(), 1e-12) << k;
  }

  // Without a reachable shot there is nothing to take the frame from: null, and the reader leaves it out.
  ShotPlan none = plan;
  for (PlannedShot& s : none.regions[0].shots) s.joints.reset();
  ASSERT_TRUE(writePlanJson(path, none, PlanJsonInfo{}));
  auto noFrame = readPlanJson(path);
  ASSERT_TRUE(noFrame) << noFrame.error().message;
  EXPECT_FALSE(noFrame->T_E_L);

  // A malformed frame is refused with its name.
  ASSERT_TRUE(writePlanJson(path, plan, PlanJsonInfo{}));
  nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
  j["laser_tcp"] = nlohmann::json::array({0.0, 0.0, 0.175, 0.0, "x", 0.0});
  std::ofstream(path) << j.dump();
  auto bad = readPlanJson(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::FileCorrupt);
  EXPECT_NE(bad.error().message.find("laser_tcp"), std::string::npos) << bad.error().message;
}
