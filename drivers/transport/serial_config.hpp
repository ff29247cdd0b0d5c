// Serial line settings (baud, framing, flow control) as configuration text ("115200 8N1") and back.
#pragma once

#include <string>
#include <string_view>

#include "core/result.hpp"

namespace graspd::drivers::transport {

enum class Parity { none, even, odd };
enum class FlowControl { none, rtscts };

struct SerialConfig {
  int baud = 115200;    // must be one of the standard termios rates (see is_standard_baud)
  int data_bits = 8;    // 5..8
  Parity parity = Parity::none;
  int stop_bits = 1;    // 1 or 2
  FlowControl flow = FlowControl::none;  // XON/XOFF is never used: the devices' binary data contains 0x11/0x13

  // "BAUD DPS[ FLOW]": "115200 8N1", "9600 7E2", "115200 8N1 rtscts" (parity N/E/O, case-insensitive;
  // flow "none" or "rtscts"). Errors name the offending token.
  static core::Result<SerialConfig> parse(std::string_view text);
  // The same text parse() reads; the flow token only when it is not none.
  std::string to_string() const;

  friend bool operator==(const SerialConfig&, const SerialConfig&) = default;
};

// True for the rates termios can set on Linux (50 … 4000000).
bool is_standard_baud(int baud);

}  // namespace graspd::drivers::transport
