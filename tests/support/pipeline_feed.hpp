// For tests that drive a capture::Pipeline directly: step i of a steady stream, one exoskeleton sample 1 ms before
// one glove sample, 10 ms a step, every channel at the given raw counts.
#pragma once

#include <cstdint>

#include "core/samples.hpp"
#include "core/subject.hpp"
#include "core/time.hpp"
#include "capture/pipeline.hpp"

namespace graspd::testing {

inline void feed_step(capture::Pipeline& p, const core::Subject& subject, core::Nanos t0, int i, std::uint16_t exo_raw,
                      std::uint16_t glove_raw = 120) {
  const core::Nanos t = t0 + i * 10 * core::kNsPerMs;
  core::ExoSample exo;
  exo.host_ns = t - core::kNsPerMs;
  exo.device_ns = i * 10 * core::kNsPerMs;
  exo.counter = static_cast<std::uint16_t>(i);
  exo.channels = static_cast<std::uint8_t>(subject.exo.channels());
  for (std::size_t c = 0; c < exo.channels; ++c) exo.raw[c] = exo_raw;
  p.on_exo(exo);
  core::GloveSample glove;
  glove.host_ns = t;
  glove.sensors = static_cast<std::uint8_t>(subject.glove.sensors);
  for (std::size_t s = 0; s < glove.sensors; ++s) glove.raw[s] = glove_raw;
  p.on_glove(glove);
}

}  // namespace graspd::testing
