// Stage timings: seconds elapsed on the steady clock since t0 (the stages' report figures).
#pragma once

#include <chrono>

namespace qc {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace qc
