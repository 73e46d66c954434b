#include "pipeline/error.hpp"

namespace skinlaser {

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument:
      return "invalid argument";
    case ErrorCode::FileNotFound:
      return "file not found";
    case ErrorCode::FileCorrupt:
      return "corrupt file";
    case ErrorCode::Io:
      return "I/O error";
    case ErrorCode::NotFound:
      return "not found";
    case ErrorCode::Unreachable:
      return "unreachable";
    case ErrorCode::Degenerate:
      return "degenerate input";
    case ErrorCode::Unsupported:
      return "unsupported";
    case ErrorCode::Timeout:
      return "timeout";
    case ErrorCode::DeviceFault:
      return "device fault";
    case ErrorCode::Cancelled:
      return "cancelled";
  }
  return "error";
}

}  // namespace skinlaser
