#pragma once
// Error values for parsers and pipeline steps: tl::expected<T, Error> carries either a result or a
// message that names what failed (file, key, region...) and why.
#include <string>
#include <tl/expected.hpp>

namespace skinlaser {

enum class ErrorCode {
  InvalidArgument,  ///< a parameter is out of range, NaN, or inconsistent
  FileNotFound,
  FileCorrupt,  ///< the file exists but its content is malformed, truncated or empty
  Io,           ///< reading or writing failed at the OS level
  NotFound,     ///< e.g. no face in the image
  Unreachable,  ///< a pose the robot cannot reach
  Degenerate,   ///< geometry too small or ill-conditioned to compute with
  Unsupported,
  Timeout,      ///< a device did not answer or reach a state in time
  DeviceFault,  ///< a device refused a command or reports a fault (e.g. a protective stop)
  Cancelled,    ///< the operator cancelled the task
};

struct Error {
  ErrorCode code = ErrorCode::InvalidArgument;
  std::string message;
};

template <class T>
using Expected = tl::expected<T, Error>;

inline tl::unexpected<Error> makeError(ErrorCode code, std::string message) {
  return tl::unexpected<Error>(Error{code, std::move(message)});
}

const char* toString(ErrorCode code);

}  // namespace skinlaser
