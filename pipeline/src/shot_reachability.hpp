#pragma once
// The arm's joints for each shot of a region, in plan order (shot_plan.hpp). The first shot may take any
// arm branch near the plan's seed; each next one stays on the previous shot's branch, and the move from
// the previous shot of its row to it is checked as the treatment makes it (planShotToShot; between rows
// the treatment may hop). A shot whose beam along the normal cannot be reached that way (a wrist
// singularity where the skin turns sideways, a joint limit) takes the smallest tilt off the normal, 1
// degree steps in 8 directions, with which it can:
//  - first, a tilt whose pose is reachable and whose move from the previous shot the arm can follow;
//  - where none is and the previous shot is on the same row, it is given another of its usable tilts if
//    that lets this one, tilted the same way, be reached with a move the arm can follow (a row passing
//    straight through the direction of the wrist's axis goes round it only if both shots beside it turn
//    the same way);
//  - where that fails too, the last two to four shots of the row are turned the same way with it, each by
//    the least tilt that way that keeps the moves followed (a row crossing that direction at a slant has
//    to start turning some shots before);
//  - where that fails too, the first tilt that is reachable at all: the treatment hops to the shot;
//  - and where none is reachable, the shot is marked unreachable with the reason.
#include "pipeline/shot_plan.hpp"

namespace skinlaser::detail {

/// Fills each shot's joints (or the reason it is unreachable), tool pose and beam tilt, and the region's
/// `unreachable` and `tilted` counts. Shots already marked unreachable (no tool pose) are left as they are.
void reachRegionShots(RegionPlan& region, const ShotPlanParams& params);

}  // namespace skinlaser::detail
