// The glove's record format from the start-up exchange a clip carries (see clip_replay_startup.hpp).
#include "recorder/clip_replay_startup.hpp"

#include <string>

#include "drivers/cyberglove/codec.hpp"

namespace graspd::recorder {
namespace {

namespace cg = drivers::cyberglove;

// Bytes a binary command takes, its letter included (0: not a command this reader knows).
std::size_t command_length(const std::string& s, std::size_t i) {
  switch (static_cast<std::uint8_t>(s[i])) {
    case cg::kCtrlC:
    case cg::kCtrlR:
    case 'S':
    case 'G': return 1;
    case '?': return 2;
    case 'F':
    case 'U':
    case 'D':
    case 'L':
    case 'N': return 2;
    case 'M': return 4;
    case 'T': return 5;
    case cg::kHiresPrefix: return i + 1 < s.size() && s[i + 1] == 'e' ? 3 : 2;  // 1eu, 1S, 1m, ...
    default: return 0;
  }
}

void read_commands(const std::string& sent, GloveStartupFormat& f) {
  for (std::size_t i = 0; i < sent.size();) {
    const std::size_t n = command_length(sent, i);
    if (n == 0 || i + n > sent.size()) return;
    const char letter = sent[i];
    const auto arg = static_cast<std::uint8_t>(sent[i + n - 1]);
    if (letter == 'U') f.status = arg != 0;
    if (letter == 'D') f.timestamp = arg != 0;
    if (letter == 'N' && !f.sensors) f.sensors = arg;
    if (letter == static_cast<char>(cg::kHiresPrefix)) f.hires = true;
    i += n;
  }
}

// The value byte of the first `? letter value NUL` answer in what the glove sent.
std::optional<int> query_answer(const std::string& received, char letter) {
  const std::string key = std::string("?") + letter;
  for (auto at = received.find(key); at != std::string::npos; at = received.find(key, at + 1)) {
    if (at + 3 < received.size() && received[at + 3] == '\0') return static_cast<std::uint8_t>(received[at + 2]);
  }
  return std::nullopt;
}

}  // namespace

GloveStartupFormat glove_format_from_startup(const ClipContents& clip) {
  std::string sent, received;
  for (const OffsetRaw& o : clip.raw) {
    if (!o.raw.startup() || o.raw.device() != v1::CLIP_DEVICE_CYBERGLOVE) continue;
    (o.raw.direction() == v1::RAW_DIRECTION_TO_DEVICE ? sent : received) += o.raw.data();
  }
  GloveStartupFormat f;
  if (sent.empty()) return f;
  read_commands(sent, f);
  if (auto n = query_answer(received, 'N')) f.sensors = *n;
  else if (!f.sensors) f.sensors = query_answer(received, 'S');
  return f;
}

}  // namespace graspd::recorder
