#include "pipeline/plan_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pipeline/cloud_io.hpp"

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

}  // namespace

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
                   {"beam_tilt", s.beamTilt}};
      if (s.joints) {
        json q = json::array();
        for (double v : *s.joints) q.push_back(v);
        shot["joints"] = q;
      } else {
        shot["joints"] = nullptr;
        shot["unreachable"] = s.unreachable;
      }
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
                   {"dropped_at_seams", r.droppedAtSeams},
                   {"path_length", r.pathLength},
                   {"max_tool_speed", r.maxToolSpeed},
                   {"treatment_time", r.treatmentTime},
                   {"coverage", coverageJson(r.coverage)},
                   {"waypoints", waypoints},
                   {"waypoints_from", waypointSource},
                   {"shots", shots}};
    regions.push_back(region);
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
                     {"coverage", coverageJson(plan.coverage)},
                     {"regions", regions}};
  return root.dump(1) + "\n";
}

Expected<void> writePlanJson(const std::string& path, const ShotPlan& plan, const PlanJsonInfo& info) {
  return writeFileAtomic(path, planToJson(plan, info));
}

}  // namespace skinlaser
