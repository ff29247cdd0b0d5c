// The CyberGlove start-up sequence (docs/device-cyberglove.md "Start-up sequence", which survives a glove
// left streaming): 0x03, settle, drain; `?G` with retries then Ctrl-R; `?S`, `?N`, `?R`; `T`, `U`, `D`, [`F`]; `S`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/driver.hpp"

namespace graspd::drivers::cyberglove {

// One reply, copied out of the decoder.
struct OwnedReply {
  ReplyKind kind = ReplyKind::echo;
  std::uint8_t letter = 0;
  std::vector<std::uint8_t> value;
};

class Handshake {
 public:
  explicit Handshake(Driver& driver) : d_(driver) {}
  // Runs the whole sequence; fills driver.info_ and leaves the glove streaming.
  core::Status run();

 private:
  core::Status stop_and_drain();
  core::Status query_status();
  core::Status restart_box();
  core::Result<std::uint8_t> query_byte(std::uint8_t letter, const char* step);
  core::Status set(std::vector<std::uint8_t> cmd, const char* step);
  core::Status start_stream();
  // Sends cmd and waits for the reply to it (records are skipped). Errors name the step and the bytes.
  core::Result<OwnedReply> transact(const std::vector<std::uint8_t>& cmd, std::uint8_t letter, const char* step,
                                    core::Nanos timeout_ns);
  core::Error failure(const char* step, const std::string& what) const;

  Driver& d_;
  std::vector<std::uint8_t> sent_;      // the last command sent
  std::vector<std::uint8_t> received_;  // bytes received since it was sent (capped)
};

// Human meaning of an error code ("glove not plugged in" for 'g').
const char* error_meaning(std::uint8_t code);

}  // namespace graspd::drivers::cyberglove
