// The JSON lines that `graspctl decode --device cyberglove` prints, shared by the tool and the replay suite:
// one object per record and the totals line.
#pragma once

#include <span>
#include <string>

#include "drivers/cyberglove/codec.hpp"

namespace graspd::drivers::cyberglove {

// {"kind":"S","raw":[...],"ticks":123|null,"status":{"plugged":..,"switch":..,"light":..}|null,"error":null|"es"}
// plus "timecode" for hires records and "angles_rad" when angles is not empty. No trailing newline.
std::string record_json(const Record& record, std::span<const double> angles_rad = {});
// {"records":N,"discarded_bytes":N,"bad_records":N}
std::string totals_json(const DecoderCounters& counters);
// What a host->device command makes the decoder wait for (a capture's '>' line, offline).
Expectation expectation_for_command(std::span<const std::uint8_t> command);

}  // namespace graspd::drivers::cyberglove
