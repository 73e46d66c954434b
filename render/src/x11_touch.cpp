// XInput 2.2 raw touch events from the X server's direct-touch devices.
#include "x11_touch.hpp"

#include <X11/Xlib.h>
#include <X11/extensions/XInput2.h>

#include <algorithm>
#include <cstring>
#include <map>

namespace skinlaser::render::detail {

namespace {

/// A touchscreen and how its raw axes map to the screen.
struct TouchScreen {
  int id = 0;
  std::string name;
  int xAxis = -1, yAxis = -1;  ///< valuator numbers
  double xMin = 0, xMax = 1, yMin = 0, yMax = 1;
};

bool labelIs(Display* display, Atom label, const char* a, const char* b) {
  if (label == None) return false;
  char* name = XGetAtomName(display, label);
  if (!name) return false;
  const bool is = std::strcmp(name, a) == 0 || std::strcmp(name, b) == 0;
  XFree(name);
  return is;
}

}  // namespace

struct X11Touch::Impl {
  Display* display = nullptr;
  int opcode = 0;
  std::vector<TouchScreen> screens;
  struct Finger {
    int device = 0;
    double x = 0, y = 0;              ///< raw
    bool hasX = false, hasY = false;  ///< both axes seen (an update whose begin was missed may lack one)
  };
  std::map<std::uint32_t, Finger> fingers;  ///< by (device, touch id)

  ~Impl() {
    if (display) XCloseDisplay(display);
  }

  void findScreens() {
    screens.clear();
    int count = 0;
    XIDeviceInfo* devices = XIQueryDevice(display, XIAllDevices, &count);
    for (int i = 0; i < count; ++i) {
      const XIDeviceInfo& d = devices[i];
      if (d.use != XISlavePointer && d.use != XIFloatingSlave) continue;
      bool direct = false;
      TouchScreen s;
      s.id = d.deviceid;
      s.name = d.name ? d.name : "?";
      for (int c = 0; c < d.num_classes; ++c) {
        if (d.classes[c]->type == XITouchClass) {
          direct = reinterpret_cast<const XITouchClassInfo*>(d.classes[c])->mode == XIDirectTouch;
        } else if (d.classes[c]->type == XIValuatorClass) {
          const auto* v = reinterpret_cast<const XIValuatorClassInfo*>(d.classes[c]);
          if (v->max <= v->min) continue;
          if (labelIs(display, v->label, "Abs MT Position X", "Abs X") && s.xAxis < 0) {
            s.xAxis = v->number;
            s.xMin = v->min;
            s.xMax = v->max;
          } else if (labelIs(display, v->label, "Abs MT Position Y", "Abs Y") && s.yAxis < 0) {
            s.yAxis = v->number;
            s.yMin = v->min;
            s.yMax = v->max;
          }
        }
      }
      if (direct && s.xAxis >= 0 && s.yAxis >= 0) screens.push_back(s);
    }
    if (devices) XIFreeDeviceInfo(devices);
  }

  void onRaw(int evtype, const XIRawEvent& raw) {
    const auto screen =
        std::find_if(screens.begin(), screens.end(), [&](const TouchScreen& s) { return s.id == raw.sourceid; });
    if (screen == screens.end()) return;  // a touchpad or an unknown device
    const std::uint32_t key = (static_cast<std::uint32_t>(raw.sourceid) << 24) ^ static_cast<std::uint32_t>(raw.detail);
    if (evtype == XI_RawTouchEnd) {
      fingers.erase(key);
      return;
    }
    Finger& f = fingers[key];
    f.device = raw.sourceid;
    const double* value = raw.valuators.values;
    for (int axis = 0; axis < raw.valuators.mask_len * 8; ++axis) {
      if (!XIMaskIsSet(raw.valuators.mask, axis)) continue;
      if (axis == screen->xAxis) {
        f.x = *value;
        f.hasX = true;
      }
      if (axis == screen->yAxis) {
        f.y = *value;
        f.hasY = true;
      }
      ++value;
    }
  }
};

X11Touch::X11Touch(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
X11Touch::~X11Touch() = default;

std::unique_ptr<X11Touch> X11Touch::open(std::string& why) {
  auto impl = std::make_unique<Impl>();
  impl->display = XOpenDisplay(nullptr);
  if (!impl->display) {
    why = "no X display for touch input";
    return nullptr;
  }
  int event = 0, error = 0;
  if (!XQueryExtension(impl->display, "XInputExtension", &impl->opcode, &event, &error)) {
    why = "the X server has no XInput extension: no touch gestures";
    return nullptr;
  }
  int major = 2, minor = 2;
  if (XIQueryVersion(impl->display, &major, &minor) != Success || major < 2 || (major == 2 && minor < 2)) {
    why = "the X server's XInput is " + std::to_string(major) + "." + std::to_string(minor) +
          ", touch needs 2.2: no touch gestures";
    return nullptr;
  }
  impl->findScreens();
  // Raw touches of every device through the master pointers (each once), and device changes (a touchscreen
  // plugged in).
  unsigned char touchBits[XIMaskLen(XI_LASTEVENT)] = {};
  XISetMask(touchBits, XI_RawTouchBegin);
  XISetMask(touchBits, XI_RawTouchUpdate);
  XISetMask(touchBits, XI_RawTouchEnd);
  unsigned char hierarchyBits[XIMaskLen(XI_LASTEVENT)] = {};
  XISetMask(hierarchyBits, XI_HierarchyChanged);
  XIEventMask masks[2] = {{XIAllMasterDevices, sizeof touchBits, touchBits},
                          {XIAllDevices, sizeof hierarchyBits, hierarchyBits}};
  XISelectEvents(impl->display, DefaultRootWindow(impl->display), masks, 2);
  XFlush(impl->display);
  return std::unique_ptr<X11Touch>(new X11Touch(std::move(impl)));
}

bool X11Touch::poll() {
  bool changed = false;
  Display* display = m_impl->display;
  while (XPending(display) > 0) {
    XEvent event;
    XNextEvent(display, &event);
    XGenericEventCookie& cookie = event.xcookie;
    if (cookie.type != GenericEvent || cookie.extension != m_impl->opcode || !XGetEventData(display, &cookie)) continue;
    if (cookie.evtype == XI_HierarchyChanged) {
      m_impl->findScreens();
      m_impl->fingers.clear();
      changed = true;
    } else if (cookie.evtype == XI_RawTouchBegin || cookie.evtype == XI_RawTouchUpdate ||
               cookie.evtype == XI_RawTouchEnd) {
      m_impl->onRaw(cookie.evtype, *static_cast<const XIRawEvent*>(cookie.data));
    }
    XFreeEventData(display, &cookie);
  }
  return changed;
}

bool X11Touch::fingersDown() const {
  return !m_impl->fingers.empty();
}

std::vector<TouchPoint> X11Touch::touches() const {
  std::vector<TouchPoint> out;
  Display* display = m_impl->display;
  const int screen = DefaultScreen(display);
  const double width = DisplayWidth(display, screen), height = DisplayHeight(display, screen);
  for (const auto& [key, finger] : m_impl->fingers) {
    const auto s = std::find_if(m_impl->screens.begin(), m_impl->screens.end(),
                                [&](const TouchScreen& t) { return t.id == finger.device; });
    if (s == m_impl->screens.end() || !finger.hasX || !finger.hasY) continue;
    const double u = (finger.x - s->xMin) / (s->xMax - s->xMin), v = (finger.y - s->yMin) / (s->yMax - s->yMin);
    out.push_back({key, Eigen::Vector2f(static_cast<float>(u * width), static_cast<float>(v * height))});
  }
  return out;
}

std::string X11Touch::description() const {
  if (m_impl->screens.empty()) return "XInput 2.2: no touchscreen";
  std::string out = "XInput 2.2:";
  for (std::size_t i = 0; i < m_impl->screens.size(); ++i) {
    out += (i ? ", touchscreen " : " touchscreen ") + m_impl->screens[i].name + " (device " +
           std::to_string(m_impl->screens[i].id) + ")";
  }
  return out;
}

}  // namespace skinlaser::render::detail
