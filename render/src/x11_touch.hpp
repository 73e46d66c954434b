#pragma once
// The fingers on the X server's touchscreens, for the window's two-finger gestures. GLFW (3.3) has no
// touch input; X turns a touchscreen's first finger into pointer events, which GLFW and ImGui see as the
// mouse, and reports every finger as XInput 2.2 raw touch events. Those are read here on a display
// connection of their own: raw events are selected on the root window, so they never take the touch
// sequences from the window (which would end the pointer emulation that taps and one-finger drags use).
// Raw coordinates are the device's; they are mapped to the screen over the device's whole range (a
// touchscreen that covers the screen, X's default mapping).
#include <memory>
#include <string>
#include <vector>

#include "render/touch_gesture.hpp"

namespace skinlaser::render::detail {

class X11Touch {
 public:
  /// Null, with the reason in `why`, when there is no X display or its XInput is older than 2.2.
  static std::unique_ptr<X11Touch> open(std::string& why);
  ~X11Touch();
  X11Touch(const X11Touch&) = delete;
  X11Touch& operator=(const X11Touch&) = delete;

  /// Reads the events that have arrived; never blocks. True when the touchscreens changed (one plugged in
  /// or removed: description() says something new).
  bool poll();
  bool fingersDown() const;
  /// The fingers down, in screen pixels.
  std::vector<TouchPoint> touches() const;
  /// "XInput 2.2: touchscreen <name> (device <id>)[, ...]" or "XInput 2.2: no touchscreen".
  std::string description() const;

  struct Impl;

 private:
  explicit X11Touch(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::render::detail
