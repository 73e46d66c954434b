// render::TwoFingerGesture: pan and pinch from the fingers down in each frame.
#include "render/touch_gesture.hpp"

#include <gtest/gtest.h>

#include <vector>

using skinlaser::render::TouchPoint;
using skinlaser::render::TwoFingerGesture;
using skinlaser::render::TwoFingerStep;

namespace {

TouchPoint at(std::uint32_t id, float x, float y) {
  return {id, {x, y}};
}

TwoFingerStep feed(TwoFingerGesture& g, std::vector<TouchPoint> touches) {
  return g.update(touches);
}

}  // namespace

TEST(TwoFingerGesture, TwoFingersMovingTogetherPanByTheirMidpoint) {
  TwoFingerGesture g;
  EXPECT_FALSE(feed(g, {at(1, 100, 100), at(2, 200, 100)}).moved);  // the reference frame
  const TwoFingerStep s = feed(g, {at(1, 110, 95), at(2, 210, 95)});
  ASSERT_TRUE(s.moved);
  EXPECT_NEAR(s.pan.x(), 10.0f, 1e-4f);
  EXPECT_NEAR(s.pan.y(), -5.0f, 1e-4f);
  EXPECT_NEAR(s.pinch, 1.0f, 1e-6f);
  EXPECT_NEAR(s.centre.x(), 160.0f, 1e-4f);
  EXPECT_NEAR(s.centre.y(), 95.0f, 1e-4f);
}

TEST(TwoFingerGesture, SpreadingZoomsInAndPinchingZoomsOutWhateverTheOrderReported) {
  TwoFingerGesture g;
  feed(g, {at(7, 100, 200), at(9, 200, 200)});
  // Spread from 100 px to 120 px, the fingers reported in the other order.
  TwoFingerStep s = feed(g, {at(9, 210, 200), at(7, 90, 200)});
  ASSERT_TRUE(s.moved);
  EXPECT_NEAR(s.pinch, 1.2f, 1e-5f);
  EXPECT_NEAR(s.pan.norm(), 0.0f, 1e-4f);
  s = feed(g, {at(7, 105, 200), at(9, 195, 200)});  // 120 -> 90 px
  EXPECT_NEAR(s.pinch, 0.75f, 1e-5f);
}

TEST(TwoFingerGesture, AFingerAddedOrLiftedStartsANewReferenceAndNothingJumps) {
  TwoFingerGesture g;
  EXPECT_FALSE(feed(g, {at(1, 100, 100)}).moved);
  EXPECT_FALSE(g.holding());
  feed(g, {at(1, 100, 100), at(2, 300, 100)});
  EXPECT_TRUE(g.holding());
  // A third finger: no gesture while it is down; after it lifts the pair starts over.
  EXPECT_FALSE(feed(g, {at(1, 100, 100), at(2, 300, 100), at(3, 500, 500)}).moved);
  EXPECT_FALSE(feed(g, {at(1, 150, 100), at(2, 350, 100)}).moved);
  EXPECT_TRUE(feed(g, {at(1, 160, 100), at(2, 360, 100)}).moved);
  // One finger lifted: another finger coming down is a new pair, not a jump from the old one.
  EXPECT_FALSE(feed(g, {at(1, 160, 100)}).moved);
  EXPECT_TRUE(g.holding()) << "the finger left after a pinch must not orbit";
  EXPECT_FALSE(feed(g, {at(1, 160, 100), at(4, 600, 400)}).moved);
  feed(g, {});
  EXPECT_FALSE(g.holding());
}

TEST(TwoFingerGesture, FingersTooCloseGiveNoPinchAndAJumpIsClamped) {
  TwoFingerGesture g;  // minSpread 20 px, at most 1.5 per frame
  feed(g, {at(1, 100, 100), at(2, 110, 100)});
  TwoFingerStep s = feed(g, {at(1, 100, 100), at(2, 140, 100)});
  EXPECT_TRUE(s.moved);
  EXPECT_EQ(s.pinch, 1.0f);                         // from 10 px apart: no scale to trust
  s = feed(g, {at(1, 100, 100), at(2, 500, 100)});  // 40 -> 400 px in one frame
  EXPECT_NEAR(s.pinch, 1.5f, 1e-6f);
}
