#pragma once
// One more disk where the layout leaves a hole a little smaller than a spot: the lattice, the rim's chain
// and the gap filling leave holes wherever the lattice meets the outline or a defect of the curved skin,
// and room for another shot often appears when the shots around such a hole give way a little.
//  - The hole is the admissible point (a cell where a disk fits, clear of shots placed before) farthest
//    from every site; when it is at least a step from all of them a site is put there outright.
//  - Otherwise a site is put there and the sites around it may give way: a queue, seeded with the new
//    site, of the sites that overlap another (nearer than a step). Each moves, in the region's
//    parameters, away from its overlapping neighbours: by a share of the overlap with a movable one and
//    the whole overlap with one that stays put; the neighbours it now overlaps join the queue. Movable
//    are the sites within a few steps of the hole, and any site a move runs into up to a larger radius
//    (the room is found where there is slack: a defect, a ragged edge). A move that would leave the disk
//    off the region or near a shot placed before is turned by up to 60 degrees (sliding along the
//    edge), then halved, then dropped.
//  - When the queue empties the new site stays; if the moves run out, or the pushes stop shrinking (the
//    overlap is held between the region's edge and sites that cannot give way), everything moved goes back
//    to where it was and the hole is not tried again.
// Holes are tried largest first, until several in a row found no room; the result does not depend on
// the number of threads.
#include <cstdint>
#include <functional>
#include <vector>

#include "region_raster.hpp"
#include "surface_lattice.hpp"

namespace skinlaser::detail {

struct RelaxationParams {
  double step = 0.004;                 ///< m, least 3D distance between two sites
  double smallestHole = 0.6;           ///< holes nearer than this many steps to a site are not tried
  double neighbourhood = 3.0;          ///< steps: the sites around a hole that may move
  double largestNeighbourhood = 15.0;  ///< steps: sites this near that a move runs into may move too
  int maxMoves = 30000;                ///< moves at most before a hole is given up
  int iterations = 60;                 ///< moves per site of the neighbourhood before a hole is given up
  double overRelaxation = 1.8;         ///< factor on the share of an overlap between movable sites
  double overshoot = 0.001;            ///< pushes aim this fraction past a step (fewer moves)
  double triedRadius = 0.25;           ///< steps: holes this near one that found no room are not tried
  int failedHoles = 10;                ///< tries in a row that found no room before the search gives up
  /// A hole is given up early when the relaxation stalls: the largest push of a window of moves is still
  /// above stallFloor steps and more than stallRatio of the largest push stallLag windows before.
  int stallWindow = 500;
  int stallLag = 4;
  double stallRatio = 0.9;
  double stallFloor = 0.00625;
};

/// `sites`: the layout's sites (moved in place); `fits`: per raster cell, a disk over it is admissible;
/// `accept`: the full test of a site (disk on the region, clear of shots placed before). Returns the new
/// sites (their positions final); `sites` keeps its order.
std::vector<LatticeSite> relaxAndInsert(const RegionFrame& frame, const RegionRaster& raster,
                                        const std::vector<std::uint8_t>& fits, std::vector<LatticeSite*>& sites,
                                        const std::function<bool(const LatticeSite&)>& accept,
                                        const RelaxationParams& params);

}  // namespace skinlaser::detail
