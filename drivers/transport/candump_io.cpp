// CandumpReplay (a CanTransport over a log), CandumpWriter and CandumpRecordingTransport (see candump.hpp).
#include <algorithm>
#include <cerrno>
#include <cstring>

#include "drivers/transport/candump.hpp"

namespace graspd::drivers::transport {

CandumpReplay::CandumpReplay(std::vector<CandumpEntry> entries, std::string name, ReplayOptions options,
                             const core::Clock& clock, Sleeper sleeper)
    : entries_(std::move(entries)), name_(std::move(name)), options_(options), clock_(clock),
      sleeper_(std::move(sleeper)) {
  if (!(options_.speed > 0.0)) options_.speed = 1.0;
}

core::Result<std::unique_ptr<CandumpReplay>> CandumpReplay::open_file(const std::string& path, ReplayOptions options,
                                                                      const core::Clock& clock, Sleeper sleeper) {
  auto entries = load_candump(path);
  if (!entries) return entries.error();
  return std::make_unique<CandumpReplay>(std::move(entries.value()), "candump:" + path, options, clock,
                                         std::move(sleeper));
}

IoResult CandumpReplay::read_frame(CanFrame& out, core::Nanos timeout_ns) {
  IoResult r;
  if (!started_) {
    started_ = true;
    start_ns_ = clock_.now_ns();
  }
  if (at_end()) {
    r.status = IoStatus::gone;
    r.message = name_ + ": end of log";
    return r;
  }
  const CandumpEntry& e = entries_[next_];
  if (options_.pacing == ReplayPacing::timed &&
      !wait_until_due(clock_, sleeper_, options_, start_ns_, e.time_ns - entries_.front().time_ns, timeout_ns)) {
    r.status = IoStatus::timeout;
    return r;
  }
  out = e.frame;
  out.host_ns = options_.host_base_ns + e.time_ns;
  r.bytes = out.dlc;
  r.host_ns = out.host_ns;
  ++next_;
  return r;
}

IoResult CandumpReplay::write_frame(const CanFrame& frame) {
  writes_.push_back(frame);
  writes_.back().host_ns = clock_.now_ns();
  IoResult r;
  r.bytes = frame.dlc;
  return r;
}

core::Result<std::unique_ptr<CandumpWriter>> CandumpWriter::open(const std::string& path, std::string interface,
                                                                 core::Nanos time_offset_ns) {
  std::FILE* f = std::fopen(path.c_str(), "we");
  if (!f) return core::make_error("candump " + path + ": open for writing: " + std::strerror(errno), errno);
  return std::unique_ptr<CandumpWriter>(new CandumpWriter(path, f, std::move(interface), time_offset_ns));
}

CandumpWriter::CandumpWriter(std::string path, std::FILE* file, std::string interface, core::Nanos offset_ns)
    : path_(std::move(path)), file_(file), interface_(std::move(interface)), offset_ns_(offset_ns) {}

CandumpWriter::~CandumpWriter() { (void)close(); }

core::Status CandumpWriter::write(const CanFrame& frame) {
  if (!file_) return core::make_error("candump " + path_ + ": write: writer is closed", EBADF);
  CandumpEntry e;
  e.time_ns = frame.host_ns + offset_ns_;
  e.interface = interface_;
  e.frame = frame;
  const std::string line = format_candump_line(e) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    return core::make_error("candump " + path_ + ": write frame " + std::to_string(frames_ + 1) + ": " +
                                std::strerror(errno),
                            errno);
  }
  ++frames_;
  return core::ok_status();
}

core::Status CandumpWriter::close() {
  if (!file_) return core::ok_status();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) return core::make_error("candump " + path_ + ": close: " + std::strerror(errno), errno);
  return core::ok_status();
}

CandumpRecordingTransport::CandumpRecordingTransport(CanTransport& inner, CandumpWriter& writer, bool log_writes,
                                                     const core::Clock& clock)
    : inner_(inner), writer_(writer), log_writes_(log_writes), clock_(clock) {}

IoResult CandumpRecordingTransport::read_frame(CanFrame& out, core::Nanos timeout_ns) {
  IoResult r = inner_.read_frame(out, timeout_ns);
  if (r.status == IoStatus::ok) {
    auto st = writer_.write(out);
    if (!st && log_status_) log_status_ = st;
  }
  return r;
}

IoResult CandumpRecordingTransport::write_frame(const CanFrame& frame) {
  IoResult r = inner_.write_frame(frame);
  if (r.status == IoStatus::ok && log_writes_) {
    CanFrame stamped = frame;
    stamped.host_ns = clock_.now_ns();
    auto st = writer_.write(stamped);
    if (!st && log_status_) log_status_ = st;
  }
  return r;
}

}  // namespace graspd::drivers::transport
