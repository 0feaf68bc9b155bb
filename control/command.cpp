#include "control/command.h"

namespace chicane::control {

const char* ToString(StatusCode c) {
  switch (c) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kDegraded: return "degraded";
    case StatusCode::kFallback: return "fallback";
    case StatusCode::kStopRequested: return "stop_requested";
    case StatusCode::kFailed: return "failed";
  }
  return "unknown";
}

}  // namespace chicane::control
