#include "pipeline/plan_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/cloud_io.hpp"
#include "pipeline/json_geometry.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json coverageJson(const CoverageResult& c) {
  return {{"phi", c.coveredFraction},
          {"overlap", c.overlapFraction},
          {"largest_gap", std::isfinite(c.largestGap) ? json(c.largestGap) : json(nullptr)},
          {"area", c.area},
          {"points", c.points}};
}

// A JSON array of three finite numbers.
bool readVec(const json& j, Eigen::Vector3d& v) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) return false;
    v[k] = j[k].get<double>();
  }
  return v.allFinite();
}

CoverageResult coverageFromJson(const json& j) {
  CoverageResult c;
  c.coveredFraction = j.value("phi", 0.0);
  c.overlapFraction = j.value("overlap", 0.0);
  c.area = j.value("area", 0.0);
  c.points = j.value("points", std::size_t{0});
  const auto gap = j.find("largest_gap");
  c.largestGap = gap != j.end() && gap->is_number() ? gap->get<double>() : INFINITY;
  return c;
}

/// Throws json::exception where a field has the wrong type (the caller names the shot).
Expected<PlannedShot> shotFromJson(const json& s, const std::string& where) {
  PlannedShot shot;
  if (!s.is_object() || !readVec(s.value("position", json()), shot.position) ||
      !readVec(s.value("normal", json()), shot.normal) || !(shot.normal.norm() > 0.5))
    return makeError(ErrorCode::FileCorrupt, where + ": position or normal missing or not finite");
  shot.normal.normalize();
  const json pose = s.value("ur_pose", json());
  if (pose.is_array() && pose.size() == 6) {
    for (std::size_t k = 0; k < 6; ++k) shot.pose.ur.v[k] = pose[k].is_number() ? pose[k].get<double>() : NAN;
    shot.pose.T_B_E = fromUrPose(shot.pose.ur);
  }
  const json q = s.value("joints", json());
  if (q.is_array() && q.size() == 6) {
    Joints joints{};
    for (std::size_t k = 0; k < 6; ++k) joints[k] = q[k].is_number() ? q[k].get<double>() : NAN;
    shot.joints = joints;
  } else {
    shot.unreachable = s.value("unreachable", std::string("unreachable"));
  }
  shot.row = s.value("row", 0);
  shot.beamTilt = s.value("beam_tilt", 0.0);
  shot.beamRoll = s.value("beam_roll", 0.0);
  if (const auto z = s.find("tof_zone"); z != s.end() && z->is_string()) {
    shot.tofZone = parseSafetyZone(z->get<std::string>());
    if (!shot.tofZone)
      return makeError(ErrorCode::FileCorrupt, where + ": unknown tof_zone '" + z->get<std::string>() + "'");
  }
  return shot;
}

Expected<RegionPlan> regionFromJson(const json& j) {
  RegionPlan r;
  r.name = j.value("name", std::string());
  r.region = parseFaceRegion(r.name).value_or(FaceRegion::Custom);
  if (const auto e = j.find("error"); e != j.end() && e->is_string()) r.error = Error{ErrorCode::Degenerate, *e};
  r.unreachable = j.value("unreachable", std::size_t{0});
  r.tilted = j.value("tilted", std::size_t{0});
  r.rolled = j.value("rolled", std::size_t{0});
  r.droppedAtSeams = j.value("dropped_at_seams", std::size_t{0});
  r.outsideOperationZone = j.value("outside_operation_zone", std::size_t{0});
  r.pathLength = j.value("path_length", 0.0);
  r.maxToolSpeed = j.value("max_tool_speed", 0.0);
  r.treatmentTime = j.value("treatment_time", 0.0);
  if (const auto c = j.find("coverage"); c != j.end() && c->is_object()) r.coverage = coverageFromJson(*c);
  const auto shots = j.find("shots");
  if (shots == j.end() || !shots->is_array())
    return makeError(ErrorCode::FileCorrupt, "region '" + r.name + "' has no shots array");
  for (const json& s : *shots) {
    const std::string where = "region '" + r.name + "' shot " + std::to_string(r.shots.size() + 1);
    try {  // a field of the wrong type: the error names the shot
      auto shot = shotFromJson(s, where);
      if (!shot) return tl::unexpected(shot.error());
      r.shots.push_back(std::move(*shot));
    } catch (const json::exception& e) {
      return makeError(ErrorCode::FileCorrupt, where + ": " + e.what());
    }
  }
  return r;
}

Expected<PlanFile> planFromJson(const json& root, const std::string& path) {
  PlanFile out;
  const std::string pattern = root.value("pattern", std::string("hex"));
  out.info.pattern = pattern == "s-path" ? ShotPattern::SPath : ShotPattern::Hex;
  out.info.spotDiameter = root.value("spot_diameter", 0.0);
  out.info.repetitionRate = root.value("repetition_rate", 0.0);
  out.info.disksCrossSeams = root.value("disks_cross_seams", false);
  out.info.source = root.value("source", std::string());
  if (!(out.info.spotDiameter > 0 && out.info.spotDiameter < 0.05))
    return makeError(ErrorCode::FileCorrupt, path + ": spot_diameter missing or out of range");
  if (const auto c = root.find("coverage"); c != root.end() && c->is_object()) out.plan.coverage = coverageFromJson(*c);
  if (const auto tcp = root.find("laser_tcp"); tcp != root.end() && !tcp->is_null()) {
    auto T_E_L = poseFromJson(*tcp);
    if (!T_E_L) return makeError(ErrorCode::FileCorrupt, path + ": laser_tcp: " + T_E_L.error().message);
    out.T_E_L = *T_E_L;
  }
  const auto regions = root.find("regions");
  if (regions == root.end() || !regions->is_array())
    return makeError(ErrorCode::FileCorrupt, path + ": no regions array");
  for (const json& j : *regions) {
    if (!j.is_object()) return makeError(ErrorCode::FileCorrupt, path + ": a region is not an object");
    auto r = regionFromJson(j);
    if (!r) return makeError(ErrorCode::FileCorrupt, path + ": " + r.error().message);
    if (out.T_E_L) {
      for (PlannedShot& shot : r->shots) shot.pose.T_B_L = shot.pose.T_B_E * *out.T_E_L;
    }
    out.plan.regions.push_back(std::move(*r));
  }
  return out;
}

}  // namespace

Expected<PlanFile> readPlanJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::FileNotFound, "cannot open " + path);
  std::stringstream text;
  text << in.rdbuf();
  const json root = json::parse(text.str(), nullptr, false);
  if (root.is_discarded()) return makeError(ErrorCode::FileCorrupt, path + ": not JSON (empty or truncated?)");
  if (!root.is_object() || root.value("format", std::string()) != "skinlaser-plan")
    return makeError(ErrorCode::FileCorrupt, path + ": not a skinlaser-plan file");
  // A field of the wrong type (a string where a number belongs) throws from value(): named, not passed on.
  try {
    return planFromJson(root, path);
  } catch (const json::exception& e) {
    return makeError(ErrorCode::FileCorrupt, path + ": " + e.what());
  }
}

std::string planToJson(const ShotPlan& plan, const PlanJsonInfo& info) {
  json regions = json::array();
  for (std::size_t ri = 0; ri < plan.regions.size(); ++ri) {
    const RegionPlan& r = plan.regions[ri];
    json shots = json::array(), waypoints = json::array();
    for (const PlannedShot& s : r.shots) {
      json shot = {{"position", vec(s.position)},
                   {"normal", vec(s.normal)},
                   {"ur_pose", json::array({s.pose.ur.v[0], s.pose.ur.v[1], s.pose.ur.v[2], s.pose.ur.v[3],
                                            s.pose.ur.v[4], s.pose.ur.v[5]})},
                   {"row", s.row},
                   {"beam_tilt", s.beamTilt},
                   {"beam_roll", s.beamRoll}};
      if (s.joints) {
        json q = json::array();
        for (double v : *s.joints) q.push_back(v);
        shot["joints"] = q;
      } else {
        shot["joints"] = nullptr;
        shot["unreachable"] = s.unreachable;
      }
      if (s.tofZone) shot["tof_zone"] = toString(*s.tofZone);
      shots.push_back(shot);
      waypoints.push_back(vec(s.position));
    }
    std::string waypointSource = "shots";
    if (ri < info.paperPaths.size() && !info.paperPaths[ri].strips.empty()) {
      waypoints = json::array();
      for (const auto& strip : info.paperPaths[ri].strips) {
        for (const PathPoint& p : strip) waypoints.push_back(vec(p.position));
      }
      waypointSource = "paper_s_path";
    }
    json region = {{"name", r.name},
                   {"pattern", toString(info.pattern)},
                   {"error", r.error ? json(r.error->message) : json(nullptr)},
                   {"shot_count", r.shots.size()},
                   {"unreachable", r.unreachable},
                   {"tilted", r.tilted},
                   {"rolled", r.rolled},
                   {"dropped_at_seams", r.droppedAtSeams},
                   {"outside_operation_zone", r.outsideOperationZone},
                   {"path_length", r.pathLength},
                   {"max_tool_speed", r.maxToolSpeed},
                   {"treatment_time", r.treatmentTime},
                   {"coverage", coverageJson(r.coverage)},
                   {"waypoints", waypoints},
                   {"waypoints_from", waypointSource},
                   {"shots", shots}};
    regions.push_back(region);
  }
  // The focal frame in the flange, as every shot's T_B_E^-1 T_B_L gives it (the same for all: a tilt or a
  // roll turns both poses), taken from the first reachable shot.
  json laserTcp = nullptr;
  for (const RegionPlan& r : plan.regions) {
    const auto shot = std::find_if(r.shots.begin(), r.shots.end(), [](const PlannedShot& s) { return s.joints; });
    if (shot == r.shots.end()) continue;
    laserTcp = poseToJson(shot->pose.T_B_E.inverse() * shot->pose.T_B_L);
    break;
  }
  const json root = {{"format", "skinlaser-plan"},
                     {"version", 1},
                     {"frame", "B"},
                     {"source", info.source},
                     {"pattern", toString(info.pattern)},
                     {"spot_diameter", info.spotDiameter},
                     {"repetition_rate", info.repetitionRate},
                     {"max_tool_speed", info.spotDiameter * info.repetitionRate},
                     {"disks_cross_seams", info.disksCrossSeams},
                     {"laser_tcp", laserTcp},
                     {"coverage", coverageJson(plan.coverage)},
                     {"regions", regions}};
  return root.dump(1) + "\n";
}

Expected<void> writePlanJson(const std::string& path, const ShotPlan& plan, const PlanJsonInfo& info) {
  return writeFileAtomic(path, planToJson(plan, info));
}

}  // namespace skinlaser
