#include "render/touch_gesture.hpp"

#include <algorithm>
#include <cmath>

namespace skinlaser::render {

TwoFingerStep TwoFingerGesture::update(std::span<const TouchPoint> touches) {
  TwoFingerStep step;
  if (touches.empty()) {
    m_havePair = false;
    m_holding = false;
    return step;
  }
  if (touches.size() >= 2) m_holding = true;
  if (touches.size() != 2) {
    m_havePair = false;
    return step;
  }
  // In the previous frame's order, so that the pair is compared finger by finger.
  const TouchPoint* a = &touches[0];
  const TouchPoint* b = &touches[1];
  if (m_havePair && a->id == m_ids[1] && b->id == m_ids[0]) std::swap(a, b);
  const bool samePair = m_havePair && a->id == m_ids[0] && b->id == m_ids[1];
  step.centre = 0.5f * (a->position + b->position);
  if (samePair) {
    step.moved = true;
    step.pan = step.centre - 0.5f * (m_positions[0] + m_positions[1]);
    const float before = (m_positions[1] - m_positions[0]).norm();
    const float now = (b->position - a->position).norm();
    if (before >= m_params.minSpread && now >= m_params.minSpread) {
      const float limit = std::max(1.0f, m_params.maxPinchPerFrame);
      step.pinch = std::clamp(now / before, 1.0f / limit, limit);
    }
  }
  m_havePair = true;
  m_ids[0] = a->id;
  m_ids[1] = b->id;
  m_positions[0] = a->position;
  m_positions[1] = b->position;
  return step;
}

}  // namespace skinlaser::render
