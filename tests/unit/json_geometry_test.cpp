// Poses and intrinsics in the project's JSON files: exact round trips, and every malformed value refused
// with a reason.
#include "pipeline/json_geometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

using namespace skinlaser;
using nlohmann::json;

TEST(JsonGeometry, PoseRoundTripsExactlyThroughText) {
  const Pose T = makePose(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix(),
                          {0.41, -0.123456789, 0.9});
  auto back = poseFromJson(json::parse(poseToJson(T).dump()));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ((back->matrix() - T.matrix()).norm(), 0.0);
}

TEST(JsonGeometry, MalformedPosesAreRefusedWithAReason) {
  json good = poseToJson(Pose::Identity());
  std::vector<std::pair<json, std::string>> cases;
  cases.push_back({json::array({1, 2, 3}), "4x4"});
  json shortRow = good;
  shortRow[2] = json::array({0, 0, 1});
  cases.push_back({shortRow, "4x4"});
  json text = good;
  text[0][3] = "0.1";
  cases.push_back({text, "finite number"});
  json scaled = good;
  scaled[0][0] = 1.1;
  cases.push_back({scaled, "rigid"});
  json mirrored = good;
  mirrored[2][2] = -1.0;
  cases.push_back({mirrored, "rigid"});
  json projective = good;
  projective[3][0] = 0.01;
  cases.push_back({projective, "rigid"});
  cases.push_back({json(), "4x4"});
  for (const auto& [j, reason] : cases) {
    auto T = poseFromJson(j);
    ASSERT_FALSE(T) << j.dump();
    EXPECT_EQ(T.error().code, ErrorCode::FileCorrupt);
    EXPECT_NE(T.error().message.find(reason), std::string::npos) << T.error().message;
  }
}

TEST(JsonGeometry, IntrinsicsRoundTripAndBadOnesAreRefused) {
  const CameraIntrinsics K{640, 480, 570.5, 571.25, 319.5, 240.75};
  auto back = intrinsicsFromJson(json::parse(intrinsicsToJson(K).dump()));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->width, 640);
  EXPECT_EQ(back->height, 480);
  EXPECT_EQ(back->fx, 570.5);
  EXPECT_EQ(back->fy, 571.25);
  EXPECT_EQ(back->cx, 319.5);
  EXPECT_EQ(back->cy, 240.75);
  for (const auto& [key, value] : std::vector<std::pair<std::string, json>>{
           {"width", 640.5}, {"height", "480"}, {"fx", -1.0}, {"fy", nullptr}, {"cx", "x"}, {"width", 0}}) {
    json j = intrinsicsToJson(K);
    j[key] = value;
    auto bad = intrinsicsFromJson(j);
    ASSERT_FALSE(bad) << key;
    EXPECT_NE(bad.error().message.find("intrinsics"), std::string::npos) << bad.error().message;
  }
  json missing = intrinsicsToJson(K);
  missing.erase("cy");
  EXPECT_FALSE(intrinsicsFromJson(missing));
}
