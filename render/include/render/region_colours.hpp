#pragma once
// The colours the console and the snapshots show the seven regions in, and a cloud recoloured by its labels.
#include <array>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/face_regions.hpp"

namespace skinlaser::render {

/// One distinct colour per region and the custom one (FaceRegion::None: grey).
Rgb regionColour(FaceRegion region);

/// Points of a selected region take its colour; of an unselected region, the skin's colour with a fifth of
/// the region's; unlabelled points keep the skin's colour, darkened. `selected` is indexed by FaceRegion (a
/// label past its end counts as unlabelled).
void colourByRegion(Cloud& cloud, std::span<const FaceRegion> labels, std::span<const bool> selected);

}  // namespace skinlaser::render
