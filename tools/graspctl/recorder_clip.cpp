// graspctl clip list | info | verify | recover.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_recover.hpp"
#include "recorder/session_manifest.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace {

using nlohmann::json;
namespace rec = graspd::recorder;

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

std::int64_t duration_ns(const rec::ClipScan& s) {
  const auto& ix = s.footer ? *s.footer : s.index;
  return ix.last_ns() - ix.first_ns();
}

json clip_json(const std::string& file, const rec::ClipScan& s) {
  json j = {{"file", file}, {"state", rec::clip_state(s)}, {"frames", s.index.frame_count()},
            {"duration_s", seconds(duration_ns(s))}};
  if (s.header) {
    j["trial_id"] = s.header->trial_id();
    j["angle_deg"] = s.header->angle_deg();
    j["attempt"] = s.header->attempt();
  }
  if (s.footer) j["status_text"] = s.footer->status_text();
  if (s.first_bad) j["first_bad"] = {{"offset", s.first_bad->offset}, {"reason", s.first_bad->reason}};
  if (!s.skipped.empty()) {
    json ranges = json::array();
    for (const rec::SkippedRange& r : s.skipped) {
      ranges.push_back({{"offset", r.offset}, {"bytes", r.length}, {"reason", r.reason}, {"frames_before", r.frames_before}});
    }
    j["skipped"] = ranges;
    j["frames_after_damage"] = s.frames_after_damage();
  }
  return j;
}

// What the header says of the device's start-up exchange (nullptr when it says nothing).
const v1::ClipStartup* startup_summary(const rec::ClipScan& s, v1::ClipDevice device) {
  if (!s.header) return nullptr;
  for (const v1::ClipStartup& st : s.header->startup()) {
    if (st.device() == device) return &st;
  }
  return nullptr;
}

// One JSON object per device whose start-up exchange the clip carries (RawChunk.startup copies).
json startup_json(const rec::ClipScan& s) {
  json out = json::array();
  for (const v1::ClipDevice d : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    const rec::StartupSeen& seen = s.startup[static_cast<std::size_t>(d)];
    if (seen.chunks() == 0) continue;
    json j = {{"device", rec::device_name(d)}, {"chunks", seen.chunks()}, {"chunks_to_device", seen.chunks_to},
              {"chunks_from_device", seen.chunks_from}, {"bytes_to_device", seen.bytes_to},
              {"bytes_from_device", seen.bytes_from}, {"first_ns", seen.first_ns}, {"last_ns", seen.last_ns}};
    if (s.header) j["before_take_s"] = seconds(s.header->start_host_ns() - seen.last_ns);
    if (const auto* h = startup_summary(s, d)) {
      j["live_ns"] = h->live_ns();
      j["dropped_chunks"] = h->dropped_chunks();
      j["dropped_bytes"] = h->dropped_bytes();
    }
    out.push_back(std::move(j));
  }
  return out;
}

// One line per device whose start-up exchange the clip carries (none for clips without: as they always read).
void print_startup_text(const rec::ClipScan& s) {
  for (const v1::ClipDevice d : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    const rec::StartupSeen& seen = s.startup[static_cast<std::size_t>(d)];
    if (seen.chunks() == 0) continue;
    std::cout << fmt::format("startup: {} {} chunks ({} host->device, {} bytes; {} device->host, {} bytes), "
                             "host_ns {}..{}",
                             rec::device_name(d), seen.chunks(), seen.chunks_to, seen.bytes_to, seen.chunks_from,
                             seen.bytes_from, seen.first_ns, seen.last_ns);
    if (s.header) std::cout << fmt::format(", {:.3f} s before the take", seconds(s.header->start_host_ns() - seen.last_ns));
    if (const auto* h = startup_summary(s, d); h && h->dropped_chunks() > 0) {
      std::cout << fmt::format("; cut short: {} chunks ({} bytes) over the recorder's cap not kept",
                               h->dropped_chunks(), h->dropped_bytes());
    }
    std::cout << "\n";
  }
}

std::optional<rec::ClipScan> load(const std::string& file) {
  auto data = rec::read_whole_file(file);
  if (!data) {
    std::cerr << "graspctl clip: " << data.error().message << "\n";
    return std::nullopt;
  }
  return rec::scan_clip(*data);
}

}  // namespace

int clip_list(const ListArgs& args) {
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(args.dir, ec)) {
    const std::string name = e.path().filename().string();
    if (ends_with(name, ".clip") || ends_with(name, ".clip.partial")) files.push_back(name);
  }
  if (ec) {
    std::cerr << "graspctl clip list: cannot read directory " << args.dir << ": " << ec.message() << "\n";
    return 1;
  }
  std::sort(files.begin(), files.end());
  auto manifest = rec::load_manifest(args.dir);
  if (!args.json) std::cout << fmt::format("{:<28} {:<11} {:>8} {:>10} {:>6} {:>7}  {}\n", "FILE", "STATE", "FRAMES",
                                           "DURATION_S", "ANGLE", "ATTEMPT", "MANIFEST");
  for (const auto& name : files) {
    const auto scan = load(args.dir + "/" + name);
    if (!scan) return 1;
    json j = clip_json(name, *scan);
    std::string in_manifest = manifest ? "absent" : "-";
    if (manifest && scan->header) {
      if (const auto* t = manifest->find(scan->header->trial_id())) in_manifest = t->status;
    }
    j["manifest_status"] = in_manifest;
    if (args.json) {
      std::cout << j.dump() << "\n";
      continue;
    }
    std::cout << fmt::format("{:<28} {:<11} {:>8} {:>10.3f} {:>6} {:>7}  {}\n", name, rec::clip_state(*scan),
                             scan->index.frame_count(), seconds(duration_ns(*scan)),
                             scan->header ? fmt::format("{:g}", scan->header->angle_deg()) : "-",
                             scan->header ? std::to_string(scan->header->attempt()) : "-", in_manifest);
  }
  return 0;
}

namespace {

void print_info_text(const std::string& file, const rec::ClipScan& s) {
  std::cout << fmt::format("file: {} ({} bytes, container version {})\nstate: {}\n", file, s.file_size,
                           s.container_version, rec::clip_state(s));
  if (s.first_bad) std::cout << "damaged: " << rec::damage_text(s) << "\n";
  if (const auto& h = s.header) {
    std::cout << fmt::format("trial: {}  session: {}  subject: {}\n", h->trial_id(), h->session_id(), h->subject_id());
    std::cout << fmt::format("object: {} center_m [{}] size_m [{}] margin_m {}\n", h->object_name(),
                             fmt::join(h->object_center_m(), ", "), fmt::join(h->object_size_m(), ", "),
                             h->object_margin_m());
    std::cout << fmt::format("angle_deg: {:g}  attempt: {}\nsoftware: {}  start_host_ns: {}\n", h->angle_deg(),
                             h->attempt(), h->software_version(), h->start_host_ns());
    for (const auto& d : h->devices()) {
      std::vector<std::string> opts;
      for (const auto& [k, v] : d.options()) opts.push_back(k + "=" + v);
      std::sort(opts.begin(), opts.end());
      std::cout << fmt::format("device: {} port {} transport {} [{}]\n", d.name(), d.port(), d.transport(),
                               fmt::join(opts, " "));
    }
  }
  const auto& ix = s.index;
  std::cout << fmt::format("chunks: {}  raw: {} (cyberglove {}, gypsy {}){}  frames: {}  events: {}\n",
                           ix.chunk_count(), ix.raw_count(), ix.raw_count_by_device(1), ix.raw_count_by_device(2),
                           ix.startup_count() ? fmt::format(" incl. {} start-up copies", ix.startup_count()) : "",
                           ix.frame_count(), ix.event_count());
  print_startup_text(s);
  const double dur = seconds(s.last_frame_ns - s.first_frame_ns);
  std::cout << fmt::format("duration_s: {:.3f}  frames span_s: {:.3f}  frame rate_hz: {:.1f}\n",
                           seconds(duration_ns(s)), dur,
                           dur > 0 ? static_cast<double>(ix.frame_count() - 1) / dur : 0.0);
  if (s.footer) {
    std::cout << fmt::format("status: {}{}{}\n", rec::status_name(s.footer->status()),
                             s.footer->status_text().empty() ? "" : " (" + s.footer->status_text() + ")",
                             s.first_bad ? " as its footer says; the file has been damaged since" : "");
  } else {
    std::cout << (s.first_bad ? "status: no footer (damaged; `graspctl clip recover` keeps every good chunk)\n"
                              : "status: no footer (unfinished; `graspctl clip recover` makes it final)\n");
  }
  for (const auto& e : s.events) {
    std::cout << fmt::format("event: {} host_ns {} {}\n", rec::event_kind_name(e.kind()), e.host_ns(), e.text());
  }
}

// The first bytes of a file that is not a clip, for its error: printable ASCII as is, anything else as \xNN.
std::string head_text(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  char buf[16] = {};
  in.read(buf, sizeof buf);
  const auto n = static_cast<std::size_t>(in.gcount());
  if (n == 0) return "nothing (the file is empty)";
  std::string out = "\"";
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(buf[i]);
    out += c >= 0x20 && c < 0x7f && c != '"' && c != '\\' ? std::string(1, static_cast<char>(c)) : fmt::format("\\x{:02x}", c);
  }
  return out + "\"" + (n == sizeof buf ? " ..." : "");
}

// A file with no good header chunk is not something info can describe or recover can mend: say what it holds.
int no_header_error(const std::string& file, const rec::ClipScan& s) {
  const std::string reason = s.first_bad ? s.first_bad->reason : std::string("no header chunk");
  if (rec::clip_state(s) == "not-a-clip") {
    std::cerr << fmt::format("graspctl clip info: {}: not a clip: {}; byte 0 holds {}\n", file,
                             reason.starts_with("not a graspd clip: ") ? reason.substr(19) : reason, head_text(file));
  } else {
    std::cerr << fmt::format("graspctl clip info: {}: no clip header: offset {}: {}\n", file,
                             s.first_bad ? s.first_bad->offset : 0, reason);
  }
  return 1;
}

}  // namespace

int clip_info(const InfoArgs& args) {
  const auto scan = load(args.file);
  if (!scan) return 1;
  if (!scan->header) return no_header_error(args.file, *scan);
  const int rc = scan->first_bad ? 1 : 0;  // a bad chunk: described all the same, and said by the exit status
  if (!args.json) {
    print_info_text(args.file, *scan);
    return rc;
  }
  json j = clip_json(args.file, *scan);
  j["bytes"] = scan->file_size;
  j["chunks"] = scan->index.chunk_count();
  j["raw"] = scan->index.raw_count();
  j["raw_cyberglove"] = scan->index.raw_count_by_device(1);
  j["raw_gypsy"] = scan->index.raw_count_by_device(2);
  j["raw_startup"] = scan->index.startup_count();
  j["startup"] = startup_json(*scan);
  j["events"] = scan->index.event_count();
  j["first_ns"] = scan->index.first_ns();
  j["last_ns"] = scan->index.last_ns();
  if (scan->header) {
    j["subject_id"] = scan->header->subject_id();
    j["session_id"] = scan->header->session_id();
    j["object_name"] = scan->header->object_name();
    j["software_version"] = scan->header->software_version();
  }
  json events = json::array();
  for (const auto& e : scan->events) {
    events.push_back({{"kind", rec::event_kind_name(e.kind())}, {"host_ns", e.host_ns()}, {"text", e.text()}});
  }
  j["event_list"] = events;
  std::cout << j.dump() << "\n";
  return rc;
}

int clip_verify(const VerifyArgs& args) {
  bool any_bad = false, any_unfinished = false;
  for (const auto& file : args.files) {
    const auto scan = load(file);
    if (!scan) {
      any_bad = true;
      continue;
    }
    const auto n = scan->index.chunk_count();
    if (scan->first_bad) {
      std::cout << fmt::format("{}: {} ({} good chunks in all)\n", file, rec::damage_text(*scan), n);
      any_bad = true;
    } else if (!scan->footer) {
      std::cout << fmt::format("{}: no footer: all {} chunks good up to offset {}; run `graspctl clip recover {}`\n",
                               file, n, scan->good_end, file);
      any_unfinished = true;
    } else if (!args.quiet) {
      std::cout << fmt::format("{}: ok: {} chunks + footer, status {}\n", file, n,
                               rec::status_name(scan->footer->status()));
    }
  }
  return any_bad ? 1 : any_unfinished ? 2 : 0;
}

int clip_recover(const RecoverArgs& args) {
  const std::string output = args.output.value_or(rec::default_recovered_path(args.file));
  const bool remove = !args.keep_partial && ends_with(args.file, ".clip.partial");
  auto r = rec::recover_clip_file(rec::PosixFileSystem::instance(), args.file, output, remove);
  if (!r) {
    std::cerr << "graspctl clip recover: " << r.error().message << "\n";
    return 1;
  }
  const auto& rc = r->recovery;
  std::string why = rec::skipped_text(rc.skipped);
  if (why.empty() && rc.cut_at) why = fmt::format("from offset {} ({})", rc.cut_at->offset, rc.cut_at->reason);
  std::cout << fmt::format("{} -> {}: kept {} bytes ({} frames), dropped {} bytes{}\n", args.file, r->output_path,
                           rc.kept_bytes, rc.frames, rc.dropped_bytes, why.empty() ? "" : ": " + why);
  return 0;
}

}  // namespace graspd::tools::recorder_cli
