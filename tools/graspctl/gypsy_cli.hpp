// Pieces shared by graspctl's gypsy commands (cmd_gypsy.cpp: decode; gypsy_emulate.cpp: emulate gypsy).
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/result.hpp"

namespace graspd::tools::gypsy_cli {

// Set by SIGINT / SIGTERM once install_stop_handlers() ran.
extern std::atomic<bool> g_stop;
void install_stop_handlers();

// "0x300" or "768" → an 11-bit base id with room for the 12 groups. Errors name the option.
core::Result<std::uint32_t> parse_base_id(const std::string& text, const std::string& option);

// Options gypsy adds to `decode` (DecodeArgs has no place for them).
struct DecodeExtras {
  std::optional<int> can_channels;
  std::optional<std::string> can_base_id;
};
DecodeExtras& decode_extras();

void add_emulate_gypsy(CLI::App& emulate);  // gypsy_emulate.cpp

}  // namespace graspd::tools::gypsy_cli
