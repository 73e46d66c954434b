#pragma once
// The robot's motion through a shot plan, planned and checked before the robot moves: the dry run and the
// treatment send exactly these steps. Per region, in plan order:
//   - a joint move to the approach pose (the first shot's flange pose backed off along the skin normal);
//   - a straight move down to the first shot, then shot to shot, each a linear move whose speed and
//     acceleration keep every joint inside its limits (linear_move.hpp; slower than the laser's pace
//     where the wrist must turn fast). The flange moves straight; where the tool turns between two shots
//     the move is split into pieces so that the laser's focal point keeps within `focalTolerance` of the
//     chord between the shots (a 20 degree turn would swing it 2.7 mm off with the focus 175 mm out; a turn
//     about the beam, which leaves the focus where it is, needs no pieces); every piece's target clears
//     the singularity margins the driver checks targets against;
//   - where the straight line between two shots cannot be followed (it passes a singularity or a joint
//     would change branch), a hop: back out along the normal, a joint move to the next shot's approach
//     pose, straight down again;
//   - after the last shot, a straight move back out along its normal.
// Where an approach or back-out pose at the full distance cannot be used (near the edge of the reach, as
// above the forehead with the arm almost stretched), half and a fifth of it are tried, then the same
// along directions turned 30 and 60 degrees from the normal towards the shoulder (which shortens the
// reach; each still leaves the skin); then, for a shot beside the wrist singularity where every straight
// way out brings the wrist's axis onto the beam, the focal point straight out along the normal while the
// tool turns 5 or 10 degrees about it.
// Then a joint move to the start joints. Unreachable shots (no joints in the plan) are left out. A step
// that cannot be made safe (an approach pose out of reach, a hop that cannot be made) is an error naming
// the region and the shot: nothing has moved yet.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/shot_plan.hpp"
#include "pipeline/shot_to_shot_move.hpp"

namespace skinlaser {

struct MotionStep {
  enum class Kind { Joint, Linear };
  Kind kind = Kind::Joint;
  Joints q{};                       ///< the target joints (a linear move's: followed along its line)
  Pose T_B_E = Pose::Identity();    ///< a linear move's target flange pose
  double speed = 0;                 ///< rad/s (joint) or m/s (linear)
  double acceleration = 0;          ///< rad/s^2 or m/s^2
  std::size_t region = 0;           ///< index into the plan's regions
  std::optional<std::size_t> shot;  ///< the shot (index into the region's shots) this move reaches
  std::string what;                 ///< "nose: shot 5", "nose: approach", "return to the start pose"...
};

struct TreatmentMotion {
  std::vector<MotionStep> steps;
  std::size_t shots = 0;    ///< shots reached (every reachable shot of the plan)
  std::size_t hops = 0;     ///< shot-to-shot lines replaced by a hop
  std::size_t slowed = 0;   ///< shot-to-shot moves slower than toolSpeed to respect the joint limits
  std::size_t split = 0;    ///< shot-to-shot moves split so that the focal point keeps to the chord
  double slowestSpeed = 0;  ///< m/s, the slowest shot-to-shot move
  double pathLength = 0;    ///< m, of the linear moves
};

Expected<TreatmentMotion> planTreatmentMotion(const ShotPlan& plan, const Joints& startJoints,
                                              const TreatmentMotionParams& params = {});

}  // namespace skinlaser
