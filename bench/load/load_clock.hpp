// graspd_load's wall-clock helper: seconds elapsed on the steady clock (tree build, setup steps, the CPU run).
#pragma once

#include <chrono>

namespace graspd::bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace graspd::bench
