// libFuzzer target for candump log parsing (drivers/transport/candump.hpp). The input is the log's text.
// Invariants (checked with __builtin_trap): every parsed frame is a valid classic CAN frame; the formatted log
// parses back to the same entries (times truncated to microseconds); parse_candump_line agrees with parse_candump.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/transport/candump.hpp"

namespace tr = graspd::drivers::transport;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

bool same_entry(const tr::CandumpEntry& a, const tr::CandumpEntry& b) {
  const graspd::core::Nanos t = a.time_ns / 1000 * 1000;
  if (t != b.time_ns || a.interface != b.interface || b.frame.host_ns != b.time_ns) return false;
  if (a.frame.id != b.frame.id || a.frame.extended != b.frame.extended || a.frame.dlc != b.frame.dlc) return false;
  for (std::size_t i = 0; i < a.frame.dlc; ++i) {
    if (a.frame.data[i] != b.frame.data[i]) return false;
  }
  return true;
}

void check_frame(const tr::CandumpEntry& e) {
  require(e.frame.dlc <= 8 && e.time_ns >= 0 && e.frame.host_ns == e.time_ns && e.line >= 1);
  require(e.frame.extended ? e.frame.id <= 0x1FFFFFFFu : e.frame.id <= 0x7FFu);
  require(!e.interface.empty());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto first = tr::parse_candump(text);
  if (!first) {
    require(first.error().message.rfind("candump line ", 0) == 0);
    return 0;
  }
  std::string log;
  for (const tr::CandumpEntry& e : *first) {
    check_frame(e);
    const std::string line = tr::format_candump_line(e);
    require(line.find('\n') == std::string::npos);
    // One line on its own parses the same as in the log.
    const auto alone = tr::parse_candump_line(line, e.line);
    require(alone.ok() && same_entry(e, *alone) && alone->line == e.line);
    log += line + "\n";
  }
  const auto second = tr::parse_candump(log);
  require(second.ok() && second->size() == first->size());
  for (std::size_t i = 0; i < first->size(); ++i) {
    require(same_entry((*first)[i], (*second)[i]));
    require(tr::format_candump_line((*second)[i]) == tr::format_candump_line((*first)[i]));
  }
  return 0;
}
