// candump log files (`candump -l` format): `(1700000000.123456) can0 301#0A0B0C0D0E0F1011`, one frame a line.
// Parsing/formatting, a CanTransport that replays a log (CandumpReplay), and a writer plus a CanTransport
// decorator that logs the frames it reads (CandumpWriter, CandumpRecordingTransport).
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/replay_timing.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

struct CandumpEntry {
  core::Nanos time_ns = 0;  // the log's timestamp (seconds.micros) in ns; frame.host_ns equals it after parsing
  std::string interface;    // "can0"
  CanFrame frame;
  int line = 0;             // 1-based line it was parsed from; 0 when not parsed
};

// One line. Ids: 3 hex digits = standard (≤ 0x7FF), 8 hex digits = extended (≤ 0x1FFFFFFF); data 0..8 bytes
// as hex pairs (`301#` is an empty frame). Remote frames (`301#R`), CAN FD (`##`) and error frames are
// rejected with a message. Errors say "line N: ..." with what is wrong.
core::Result<CandumpEntry> parse_candump_line(std::string_view line, int line_no);
// A whole log; blank lines and lines starting with '#' are skipped; times need not be sorted.
core::Result<std::vector<CandumpEntry>> parse_candump(std::string_view text);
core::Result<std::vector<CandumpEntry>> load_candump(const std::string& path);  // errors name the path
// Formats as parse_candump_line reads it (upper-case hex, as candump writes).
std::string format_candump_line(const CandumpEntry& entry);

// Contract: read_frame() returns the frames in order; frame.host_ns = options.host_base_ns + the log time.
// fast: all at once; timed: frame k at start + (t_k − t_0) / speed (start = first read), waiting through the
// sleeper at most timeout_ns. After the last frame: gone. write_frame() is recorded (writes()).
class CandumpReplay final : public CanTransport {
 public:
  CandumpReplay(std::vector<CandumpEntry> entries, std::string name, ReplayOptions options = {},
                const core::Clock& clock = core::MonotonicClock::instance(), Sleeper sleeper = thread_sleeper());
  static core::Result<std::unique_ptr<CandumpReplay>> open_file(
      const std::string& path, ReplayOptions options = {},
      const core::Clock& clock = core::MonotonicClock::instance(), Sleeper sleeper = thread_sleeper());

  const std::string& name() const override { return name_; }
  IoResult read_frame(CanFrame& out, core::Nanos timeout_ns) override;
  IoResult write_frame(const CanFrame& frame) override;
  const std::vector<CanFrame>& writes() const { return writes_; }
  bool at_end() const { return next_ >= entries_.size(); }

 private:
  std::vector<CandumpEntry> entries_;
  std::string name_;
  ReplayOptions options_;
  const core::Clock& clock_;
  Sleeper sleeper_;
  std::size_t next_ = 0;
  bool started_ = false;
  core::Nanos start_ns_ = 0;
  std::vector<CanFrame> writes_;
};

// Appends frames to a candump log, flushed per line. The line's time is frame.host_ns + time_offset_ns (pass
// the wall-clock − monotonic offset to get candump-like epoch times; 0 keeps host monotonic time, which
// CandumpReplay gives back exactly). Errors name the path.
class CandumpWriter {
 public:
  static core::Result<std::unique_ptr<CandumpWriter>> open(const std::string& path, std::string interface,
                                                           core::Nanos time_offset_ns = 0);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  core::Status write(const CanFrame& frame);
  core::Status close();
  const std::string& path() const { return path_; }
  std::size_t frames_written() const { return frames_; }

 private:
  CandumpWriter(std::string path, std::FILE* file, std::string interface, core::Nanos offset_ns);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string interface_;
  core::Nanos offset_ns_ = 0;
  std::size_t frames_ = 0;
};

// Passes frames through to `inner` and logs every frame read (and, when log_writes, every frame written,
// stamped with the clock). Logging failures are kept in log_status(), not returned.
class CandumpRecordingTransport final : public CanTransport {
 public:
  CandumpRecordingTransport(CanTransport& inner, CandumpWriter& writer, bool log_writes = false,
                            const core::Clock& clock = core::MonotonicClock::instance());
  const std::string& name() const override { return inner_.name(); }
  IoResult read_frame(CanFrame& out, core::Nanos timeout_ns) override;
  IoResult write_frame(const CanFrame& frame) override;
  const core::Status& log_status() const { return log_status_; }

 private:
  CanTransport& inner_;
  CandumpWriter& writer_;
  bool log_writes_;
  const core::Clock& clock_;
  core::Status log_status_ = core::ok_status();
};

}  // namespace graspd::drivers::transport
