// `graspctl session status DIR [--json]`: a session's progress from its session.json, offline.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>
#include <map>

#include "recorder/session_manifest.hpp"
#include "tools/graspctl/session_cli.hpp"

namespace graspd::tools::session_cli {

int run_status_offline(const StatusArgs& args) {
  auto m = recorder::load_manifest(args.dir);
  if (!m) {
    std::cerr << "graspctl session status: " << m.error().message << "\n";
    return 1;
  }
  std::map<std::string, std::uint32_t> counts;
  const recorder::ManifestTrial* next = nullptr;
  for (const auto& t : m->trials) {
    ++counts[t.status];
    if (!next && (t.status == "pending" || t.status == "recording")) next = &t;
  }
  const std::string state = m->state.empty() ? "unknown" : m->state;
  const auto total = static_cast<std::uint32_t>(m->trials.size());
  if (args.json) {
    nlohmann::json j = {{"session_id", m->session_id}, {"subject_id", m->subject_id},
                        {"object_name", m->object_name}, {"object_margin_m", m->object_margin_m},
                        {"state", state}, {"total", total},
                        {"complete", counts["complete"]}, {"incomplete", counts["incomplete"]},
                        {"failed", counts["failed"]}, {"pending", counts["pending"]},
                        {"recording", counts["recording"]}, {"next", next ? next->trial_id : ""}};
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : m->trials) {
      trials.push_back({{"trial_id", t.trial_id}, {"clip", t.clip}, {"status", t.status}, {"frames", t.frames},
                        {"duration_ns", t.duration_ns}, {"message", t.message}});
    }
    j["trials"] = trials;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << fmt::format("session {}  subject {}  object {}{}  {}\n", m->session_id, m->subject_id, m->object_name,
                           m->object_margin_m > 0 ? fmt::format(" (margin {} m)", m->object_margin_m) : "", state);
  std::cout << fmt::format("{}/{} complete, {} incomplete, {} failed, {} pending{}\n", counts["complete"], total,
                           counts["incomplete"], counts["failed"], counts["pending"] + counts["recording"],
                           counts["recording"] ? fmt::format(" ({} interrupted mid-trial: resume recovers it)",
                                                             counts["recording"])
                                               : "");
  if (next) std::cout << "next: " << next->trial_id << "\n";
  for (const auto& t : m->trials) {
    if (t.status == "pending" && t.message.empty()) continue;
    std::cout << fmt::format("  {:<14} {:<10} {:>6} frames {:>7.2f} s  {}{}\n", t.trial_id, t.status, t.frames,
                             static_cast<double>(t.duration_ns) / 1e9, t.clip, t.message.empty() ? "" : "  " + t.message);
  }
  return 0;
}

}  // namespace graspd::tools::session_cli
