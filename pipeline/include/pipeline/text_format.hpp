#pragma once
// printf-style formatting into a std::string (the messages of faults and errors that carry figures).
// The whole text is kept, however long.
#include <cstdio>
#include <string>

namespace skinlaser {

template <class... Args>
std::string formatText(const char* format, Args... args) {
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, format, args...);
  if (n < 0) return {};
  if (static_cast<std::size_t>(n) < sizeof buf) return std::string(buf, static_cast<std::size_t>(n));
  std::string out(static_cast<std::size_t>(n), '\0');
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

}  // namespace skinlaser
