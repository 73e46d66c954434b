#pragma once
// Two-finger gestures on a touchscreen: pan (the fingers' midpoint moves) and pinch (their distance
// changes), from the set of touches down in each frame. Pure: the window backend reports the touches,
// the 3D view turns the steps into camera moves.
#include <Eigen/Core>
#include <cstdint>
#include <span>

namespace skinlaser::render {

/// One finger on the screen: the touch's id (stable from touch-down to lift-off) and its position
/// (pixels, origin at the window's top-left corner).
struct TouchPoint {
  std::uint32_t id = 0;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();
};

/// The motion of two fingers since the previous frame.
struct TwoFingerStep {
  bool moved = false;                                ///< the same two fingers were down in the previous frame
  Eigen::Vector2f pan = Eigen::Vector2f::Zero();     ///< px, the midpoint's displacement
  float pinch = 1.0f;                                ///< distance now / distance before (> 1: spread, zoom in)
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();  ///< px, the midpoint now
};

struct TwoFingerGestureParams {
  float minSpread = 20.0f;        ///< px: fingers nearer than this give no pinch (their distance is all noise)
  float maxPinchPerFrame = 1.5f;  ///< a frame's pinch is clamped to [1 / this, this] (a missed frame, a jump)
};

class TwoFingerGesture {
 public:
  explicit TwoFingerGesture(const TwoFingerGestureParams& params = {}) : m_params(params) {}

  /// The touches down now, in any order. A step moves only when exactly two fingers are down and they are
  /// the two of the previous frame: a finger added or lifted starts a new reference, so nothing jumps.
  TwoFingerStep update(std::span<const TouchPoint> touches);

  /// From the moment a second finger touches until every finger is lifted: the one finger left after a
  /// pinch must not turn the view (its touch still drives the pointer).
  bool holding() const { return m_holding; }

 private:
  TwoFingerGestureParams m_params;
  bool m_havePair = false;
  bool m_holding = false;
  std::uint32_t m_ids[2] = {0, 0};
  Eigen::Vector2f m_positions[2] = {Eigen::Vector2f::Zero(), Eigen::Vector2f::Zero()};
};

}  // namespace skinlaser::render
