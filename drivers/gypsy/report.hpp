// JSON-lines text of Gypsy frames, samples and totals: what `graspctl decode --device gypsy` prints and what the
// replay regression files hold (one formatter, so both always agree).
#pragma once

#include <string>

#include "core/samples.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/driver.hpp"

namespace graspd::drivers::gypsy {

// {"counter":N,"flags":N,"channels":[...],"gyro":[x,y,z]|null}; gyro as the raw int16 values (units 0.01 °/s).
std::string frame_json(const Frame& frame);
// The same keys from a driver sample, then "device_ns", then (with_host) "host_ns".
std::string sample_json(const core::ExoSample& sample, bool with_host);
// {"frames":N,"discarded_bytes":N,"bad_frames":N,"gaps":N}
std::string totals_json(std::uint64_t frames, std::uint64_t discarded_bytes, std::uint64_t bad_frames,
                        std::uint64_t gaps);
// totals_json's keys from a driver's health, then "lost_frames", "reconnects" (and with_rate: "rate_hz").
std::string health_json(const Health& health, bool with_rate);

}  // namespace graspd::drivers::gypsy
