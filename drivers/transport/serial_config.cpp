// SerialConfig text form: "115200 8N1 [rtscts]".
#include "drivers/transport/serial_config.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <vector>

namespace graspd::drivers::transport {
namespace {

constexpr std::array<int, 30> kStandardBauds = {
    50,     75,     110,    134,    150,     200,     300,     600,     1200,    1800,    2400,
    4800,   9600,   19200,  38400,  57600,   115200,  230400,  460800,  500000,  576000,  921600,
    1000000, 1152000, 1500000, 2000000, 2500000, 3000000, 3500000, 4000000};

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

core::Error bad(std::string_view text, const std::string& what) {
  return core::make_error("serial settings '" + std::string(text) + "': " + what);
}

core::Status parse_framing(std::string_view tok, std::string_view text, SerialConfig& c) {
  if (tok.size() != 3) return bad(text, "framing '" + std::string(tok) + "' must look like 8N1");
  if (tok[0] < '5' || tok[0] > '8') return bad(text, "data bits '" + std::string(1, tok[0]) + "' must be 5..8");
  c.data_bits = tok[0] - '0';
  switch (std::toupper(static_cast<unsigned char>(tok[1]))) {
    case 'N': c.parity = Parity::none; break;
    case 'E': c.parity = Parity::even; break;
    case 'O': c.parity = Parity::odd; break;
    default: return bad(text, "parity '" + std::string(1, tok[1]) + "' must be N, E or O");
  }
  if (tok[2] != '1' && tok[2] != '2') return bad(text, "stop bits '" + std::string(1, tok[2]) + "' must be 1 or 2");
  c.stop_bits = tok[2] - '0';
  return core::ok_status();
}

}  // namespace

bool is_standard_baud(int baud) {
  return baud > 0 && std::find(kStandardBauds.begin(), kStandardBauds.end(), baud) != kStandardBauds.end();
}

core::Result<SerialConfig> SerialConfig::parse(std::string_view text) {
  const auto toks = split(text);
  if (toks.size() < 2 || toks.size() > 3) return bad(text, "want 'BAUD 8N1 [rtscts|none]'");
  SerialConfig c;
  const auto baud_tok = toks[0];
  auto [p, ec] = std::from_chars(baud_tok.data(), baud_tok.data() + baud_tok.size(), c.baud);
  if (ec != std::errc() || p != baud_tok.data() + baud_tok.size()) {
    return bad(text, "baud '" + std::string(baud_tok) + "' is not a number");
  }
  if (!is_standard_baud(c.baud)) return bad(text, "baud " + std::to_string(c.baud) + " is not a standard rate");
  if (auto st = parse_framing(toks[1], text, c); !st) return st.error();
  if (toks.size() == 3) {
    if (toks[2] == "rtscts") c.flow = FlowControl::rtscts;
    else if (toks[2] == "none") c.flow = FlowControl::none;
    else return bad(text, "flow control '" + std::string(toks[2]) + "' must be rtscts or none");
  }
  return c;
}

std::string SerialConfig::to_string() const {
  const char parity_char = parity == Parity::none ? 'N' : parity == Parity::even ? 'E' : 'O';
  std::string out = std::to_string(baud) + " " + std::to_string(data_bits) + parity_char + std::to_string(stop_bits);
  if (flow == FlowControl::rtscts) out += " rtscts";
  return out;
}

}  // namespace graspd::drivers::transport
