// Writing capture files as bytes move (CaptureWriter), and a ByteTransport decorator that logs both directions
// of another transport into one (RecordingTransport) — what `graspctl capture` and the daemon's raw log use.
#pragma once

#include <cstdio>
#include <memory>
#include <span>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// Appends chunks to a capture file. Times in the file are relative to the writer's start (the clock's time at
// open()). The header gets `# host_start_ns: N` (the absolute start, host CLOCK_MONOTONIC) unless the caller set
// it, so captures of two devices recorded together can be aligned. Every append is flushed to the kernel, so a
// crash loses at most the chunk being written. Errors name the path and the step.
class CaptureWriter {
 public:
  static core::Result<std::unique_ptr<CaptureWriter>> open(
      const std::string& path, CaptureHeader header,
      const core::Clock& clock = core::MonotonicClock::instance());
  ~CaptureWriter();
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  // Logs a chunk stamped now (clock time − start).
  core::Status append(Direction dir, std::span<const std::uint8_t> bytes);
  // Logs a chunk that happened at host_ns (absolute, same clock); times before the start are clamped to 0 and
  // times never go backwards in the file (clamped to the previous chunk's time).
  core::Status append_at(Direction dir, std::span<const std::uint8_t> bytes, core::Nanos host_ns);
  // Closes the file; later appends fail. Called by the destructor.
  core::Status close();

  const std::string& path() const { return path_; }
  core::Nanos start_ns() const { return start_ns_; }
  std::size_t chunks_written() const { return chunks_; }

 private:
  CaptureWriter(std::string path, std::FILE* file, const core::Clock& clock, core::Nanos start_ns);
  std::string path_;
  std::FILE* file_ = nullptr;
  const core::Clock& clock_;
  core::Nanos start_ns_ = 0;
  core::Nanos last_t_ns_ = 0;
  std::size_t chunks_ = 0;
};

// Passes everything through to `inner` and logs bytes read ('<', stamped with the read's host_ns) and bytes
// written ('>', stamped now by the writer's clock; only what was actually written). A failure to log does not
// fail the transport call: it is kept in log_status() (the first failure) for the caller to check.
class RecordingTransport final : public ByteTransport {
 public:
  // Non-owning: inner and writer must outlive this object.
  RecordingTransport(ByteTransport& inner, CaptureWriter& writer);
  // Owning variant.
  RecordingTransport(std::unique_ptr<ByteTransport> inner, std::unique_ptr<CaptureWriter> writer);

  const std::string& name() const override { return inner_->name(); }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override { inner_->discard_input(); }
  int native_handle() const override { return inner_->native_handle(); }

  const core::Status& log_status() const { return log_status_; }
  CaptureWriter& writer() { return *writer_; }

 private:
  void note(const core::Status& s);
  std::unique_ptr<ByteTransport> owned_inner_;
  std::unique_ptr<CaptureWriter> owned_writer_;
  ByteTransport* inner_;
  CaptureWriter* writer_;
  core::Status log_status_ = core::ok_status();
};

}  // namespace graspd::drivers::transport
