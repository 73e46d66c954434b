#include "shot_reachability.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

namespace skinlaser::detail {
namespace {

constexpr double kTiltStep = 1.0 * std::numbers::pi / 180.0;
constexpr int kTiltDirections = 8;
// What "well clear" and "differ little" mean for clearlyFollowed: |sin q5|, |sin q3| >= 0.3 (17 degrees),
// the wrist point 50 mm from the shoulder's plane, no joint turning more than 0.5 rad.
constexpr double kClearWrist = 0.3, kClearElbow = 0.3, kClearShoulder = 0.05, kNearJoints = 0.5;
// Consecutive shots of a row farther apart than this many spots, or whose normals differ by more than
// this angle, are not a move along the row (the reachability check tilts no beam for it).
constexpr double kRowGapSpots = 3.0, kRowTurn = 15.0 * std::numbers::pi / 180.0;
// At most this many shots before one that cannot follow are turned with it.
constexpr std::size_t kTurnBack = 4;

struct Beam {
  ShotToolPose pose;
  double tilt = 0;
  int direction = -1;  ///< which of the tilt directions (-1: along the normal)
};

/// A shot's pose with its joints, as chosen.
struct Choice {
  Beam beam;
  Joints q{};
};

/// Two poses well clear of every singularity whose joints differ little: the straight move between them
/// is one the arm follows, without checking it along the way (the treatment checks every move again).
bool clearlyFollowed(const Joints& a, const Joints& b) {
  for (int i = 0; i < 6; ++i) {
    if (std::abs(a[i] - b[i]) > kNearJoints) return false;
  }
  for (const Joints& q : {a, b}) {
    const SingularityMeasure m = singularityDistances(q);
    if (m.wrist < kClearWrist || m.elbow < kClearElbow || m.shoulder < kClearShoulder) return false;
  }
  return true;
}

class RegionReach {
 public:
  explicit RegionReach(const ShotPlanParams& params) : m_p(params), m_motion(params.motion) {
    m_motion.T_E_L = params.tool.T_E_L;
  }

  /// The shot's beam tilted off the normal, smallest tilt first, after those in `out` (its beam along the
  /// normal, the pose as laid out).
  void addTilted(const PlannedShot& shot, std::vector<Beam>& out) const {
    const Eigen::Vector3d u = shot.normal.unitOrthogonal(), v = shot.normal.cross(u);
    for (double tilt = kTiltStep; tilt <= m_p.maxBeamTilt + 1e-12; tilt += kTiltStep) {
      for (int j = 0; j < kTiltDirections; ++j) {
        const double phi = 2 * std::numbers::pi * j / kTiltDirections;
        const Eigen::Vector3d n =
            std::cos(tilt) * shot.normal + std::sin(tilt) * (std::cos(phi) * u + std::sin(phi) * v);
        if (auto pose = toolPoseForShot(shot.position, n, m_p.tool)) out.push_back({*pose, tilt, j});
      }
    }
  }

  /// The beam's joints from the previous shot's choice (any branch near the seed for the first shot).
  Expected<Joints> reach(const Beam& beam, const std::optional<Choice>& previous) const {
    return previous ? checkReachable(beam.pose.T_B_E, previous->q) : findReachable(beam.pose.T_B_E, m_p.seed);
  }

  /// The beam reached from the previous shot's joints, with a move from it that the arm can follow when
  /// `move` is set.
  std::optional<Choice> followed(const Beam& beam, const std::optional<Choice>& previous, bool move = true) const {
    auto q = reach(beam, previous);
    if (!q) return std::nullopt;
    if (move && previous && !clearlyFollowed(previous->q, *q) &&
        !planShotToShot(previous->beam.pose.T_B_E, beam.pose.T_B_E, previous->q, m_motion)) {
      return std::nullopt;
    }
    return Choice{beam, *q};
  }

  /// The first of the beams (of those tilted in `direction`, if given) that is followed.
  std::optional<Choice> firstFollowed(std::span<const Beam> beams, const std::optional<Choice>& previous,
                                      bool move = true, std::optional<int> direction = std::nullopt) const {
    for (const Beam& b : beams) {
      if (direction && b.direction != *direction) continue;
      if (auto c = followed(b, previous, move)) return c;
    }
    return std::nullopt;
  }

 private:
  const ShotPlanParams& m_p;
  TreatmentMotionParams m_motion;
};

void assign(PlannedShot& shot, const Choice& c) {
  shot.pose = c.beam.pose;
  shot.beamTilt = c.beam.tilt;
  shot.joints = c.q;
  shot.unreachable.clear();
}

/// A shot reached on the current row, with its beams (the tilted ones once tried) and what was chosen.
struct RowShot {
  PlannedShot* shot = nullptr;
  std::vector<Beam> beams;
  Choice choice;
  std::optional<Choice> before;  ///< the choice of the shot reached before it
  bool inRow = false;            ///< its move from that shot is along the row
};

/// The last `back` shots of the row and `beams` (the next shot's) all tilted the same way, each the least
/// tilt that way it can take with a move the arm can follow from the one before: the choices, or none.
std::optional<std::vector<Choice>> turnedTogether(const RegionReach& reach, std::vector<RowShot>& row, std::size_t back,
                                                  std::span<const Beam> beams) {
  const std::size_t first = row.size() - back;
  for (std::size_t k = first; k < row.size(); ++k) {
    if (row[k].beams.size() == 1) reach.addTilted(*row[k].shot, row[k].beams);
  }
  for (int direction = 0; direction < kTiltDirections; ++direction) {
    std::vector<Choice> chosen;
    std::optional<Choice> from = row[first].before;
    for (std::size_t k = first; k <= row.size(); ++k) {
      const bool last = k == row.size();
      auto c = reach.firstFollowed(last ? beams : std::span<const Beam>(row[k].beams).subspan(1), from,
                                   last || row[k].inRow, direction);
      if (!c) break;
      chosen.push_back(*c);
      from = c;
    }
    if (chosen.size() == back + 1) return chosen;
  }
  return std::nullopt;
}

}  // namespace

void reachRegionShots(RegionPlan& region, const ShotPlanParams& params) {
  const RegionReach reach(params);
  // The shots reached on the current row, the last one the shot reached before this one (none yet: empty).
  std::vector<RowShot> row;
  // What was chosen for the shot reached before this one (as the turns below leave it).
  auto lastChoice = [&row]() -> std::optional<Choice> {
    if (row.empty()) return std::nullopt;
    return row.back().choice;
  };
  for (PlannedShot& shot : region.shots) {
    if (!shot.unreachable.empty()) continue;
    const std::optional<Choice> previous = lastChoice();
    // The beam along the normal first; the tilted ones only if it will not do.
    std::vector<Beam> beams{{shot.pose, 0.0, -1}};
    // Between rows the treatment may hop (the moves along a row are the ones to keep), and where a row
    // jumps across a gap in the region (shots farther apart than a few spots) or turns over a fold (normals
    // further apart than a few degrees of tilt could make up): no beam is tilted for such a move.
    const double rowGap = kRowGapSpots * params.layout.spotDiameter;
    const PlannedShot* previousShot = row.empty() ? nullptr : row.back().shot;
    const bool sameRow = previousShot && previousShot->row == shot.row &&
                         (previousShot->position - shot.position).squaredNorm() <= rowGap * rowGap &&
                         previousShot->normal.dot(shot.normal) >= std::cos(kRowTurn);
    std::optional<Choice> choice = reach.firstFollowed(beams, previous, sameRow);
    if (!choice) {
      reach.addTilted(shot, beams);
      choice = reach.firstFollowed(std::span(beams).subspan(1), previous, sameRow);
    }
    if (!choice && sameRow) {
      // Another usable tilt for the previous shot of the row (any of them, the least tilt first), from the
      // one before it, that lets this one follow tilted the same way (the two go round what lies between
      // them on the same side).
      RowShot& last = row.back();
      if (last.beams.size() == 1) reach.addTilted(*last.shot, last.beams);
      for (std::size_t k = 1; k < last.beams.size() && !choice; ++k) {
        auto other = reach.followed(last.beams[k], last.before, last.inRow);
        if (!other) continue;
        if (auto next = reach.firstFollowed(beams, other, true, last.beams[k].direction)) {
          assign(*last.shot, *other);
          last.choice = *other;
          choice = next;
        }
      }
    }
    if (!choice && sameRow) {
      // The last few shots of the row turned the same way with it, each by the least tilt that way (a row
      // crossing the wrist's axis at a slant needs the turn to start some shots before).
      for (std::size_t back = 2; back <= std::min<std::size_t>(kTurnBack, row.size()) && !choice; ++back) {
        if (auto turned = turnedTogether(reach, row, back, beams)) {
          for (std::size_t k = 0; k < back; ++k) {
            RowShot& r = row[row.size() - back + k];
            assign(*r.shot, (*turned)[k]);
            r.choice = (*turned)[k];
            if (k + 1 < back) row[row.size() - back + k + 1].before = r.choice;
          }
          choice = turned->back();
        }
      }
    }
    std::optional<Error> why;
    if (!choice) {
      // Reachable, but the treatment hops to it (from the previous shot's choice, turned or not).
      const std::optional<Choice> from = lastChoice();
      for (const Beam& b : beams) {
        auto q = reach.reach(b, from);
        if (q) {
          choice = Choice{b, *q};
          break;
        }
        if (!why) why = q.error();
      }
    }
    if (!choice) {
      shot.unreachable = why->message;
      shot.joints.reset();
      continue;
    }
    assign(shot, *choice);
    const std::optional<Choice> before = lastChoice();
    if (!sameRow) row.clear();
    row.push_back({&shot, std::move(beams), *choice, before, sameRow});
  }
  region.unreachable = region.tilted = 0;
  for (const PlannedShot& shot : region.shots) {
    region.unreachable += !shot.joints.has_value();
    region.tilted += shot.joints && shot.beamTilt > 0;
  }
}

}  // namespace skinlaser::detail
