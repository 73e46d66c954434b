#include "render/region_colours.hpp"

namespace skinlaser::render {

Rgb regionColour(FaceRegion region) {
  static constexpr std::array<Rgb, kRegionLabelCount> kColours = {
      Rgb{128, 128, 128}, Rgb{230, 80, 80},   Rgb{240, 160, 60}, Rgb{80, 160, 230}, Rgb{90, 200, 200},
      Rgb{120, 200, 90},  Rgb{200, 110, 220}, Rgb{240, 220, 80}, Rgb{250, 250, 250}};
  const auto k = static_cast<std::size_t>(region);
  return k < kColours.size() ? kColours[k] : kColours[0];
}

void colourByRegion(Cloud& cloud, std::span<const FaceRegion> labels, std::span<const bool> selected) {
  if (labels.size() != cloud.size()) return;
  cloud.hasColors = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Rgb& c = cloud.points[i].c;
    const auto k = static_cast<std::size_t>(labels[i]);
    if (labels[i] == FaceRegion::None || k >= selected.size()) {
      for (auto& v : c) v = static_cast<std::uint8_t>(v * 0.55);
      continue;
    }
    const Rgb r = regionColour(labels[i]);
    for (std::size_t j = 0; j < 3; ++j) {
      c[j] = selected[k] ? r[j] : static_cast<std::uint8_t>(0.2 * r[j] + 0.8 * c[j]);
    }
  }
}

}  // namespace skinlaser::render
