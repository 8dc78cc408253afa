#include "tidewatch/core/control_types.hpp"

namespace tidewatch {

const char* to_string(EscapeSource source) {
  switch (source) {
    case EscapeSource::kRoi: return "roi";
    case EscapeSource::kUpwardFallback: return "upward_fallback";
    case EscapeSource::kNeutral: return "neutral";
  }
  return "neutral";
}

}  // namespace tidewatch
