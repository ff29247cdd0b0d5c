// ClipWriter: one trial's clip, crash-safe. Writes <dir>/<name>.clip.partial, hands bytes to the kernel and
// fsyncs at least every sync_interval_ns of recording time (bytes reach the kernel every write_interval_ns) (time is an argument), and on finish() writes the
// footer, fsyncs, renames to <name>.clip and fsyncs the directory. A write error (ENOSPC, EIO) is sticky: the
// trial is failed, every later call returns the same error, and the partial file is cut back to its last whole
// chunk so it still reads (and recovers) cleanly.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "graspd/v1/clip.pb.h"
#include "recorder/clip_format.hpp"
#include "recorder/file_sink.hpp"

namespace graspd::recorder {

struct ClipWriterOptions {
  core::Nanos sync_interval_ns = 100 * core::kNsPerMs;  // fsync at least this often (the power-loss bound)
  // Buffered bytes go to the kernel at least this often. A killed process loses only what was still buffered
  // (the page cache survives it), so this is the kill -9 loss bound; it must not exceed sync_interval_ns.
  core::Nanos write_interval_ns = 10 * core::kNsPerMs;
  std::size_t buffer_bytes = 256 * 1024;                // handed to the kernel early when the buffer fills
  std::uint64_t frame_index_stride = 256;               // every Nth frame goes into the footer's seek index
};

class ClipWriter {
 public:
  // Creates <dir>/<name>.clip.partial and makes the preamble and header durable (file and directory entry).
  static core::Result<std::unique_ptr<ClipWriter>> open(FileSystem& fs, const std::string& dir,
                                                        const std::string& name, const v1::ClipHeader& header,
                                                        core::Nanos now_ns, ClipWriterOptions options = {});
  ~ClipWriter();  // without finish(): hands buffered bytes to the kernel, leaves the .partial (as a crash would)
  ClipWriter(const ClipWriter&) = delete;
  ClipWriter& operator=(const ClipWriter&) = delete;

  // A chunk with startup set (a copy of the device's start-up exchange, CLIP_FORMAT.md) counts in raw_count and
  // startup_count but not in the footer's first_ns / last_ns.
  core::Status append_raw(const v1::RawChunk& raw, core::Nanos now_ns);
  core::Status append_frame(const v1::ClipFrame& frame, core::Nanos now_ns);
  core::Status append_event(const v1::TrialEvent& event, core::Nanos now_ns);
  // Syncs when the interval has passed; call it when no data arrives so the bound holds while idle.
  core::Status tick(core::Nanos now_ns);

  // Writes the footer with this status, syncs, renames to <name>.clip, syncs the directory. Returns the path.
  // After a write error it returns that error (the file is then kept_path(): sealed as FAILED when the footer
  // fitted, else the .partial cut back to its last whole chunk).
  core::Result<std::string> finish(v1::ClipStatus status, const std::string& status_text, core::Nanos now_ns);

  const std::string& partial_path() const { return partial_path_; }
  const std::string& final_path() const { return final_path_; }
  // The file on disk: final_path() once finished or sealed as failed, else partial_path().
  const std::string& kept_path() const { return finished_ || sealed_failed_ ? final_path_ : partial_path_; }
  bool failed() const { return error_.has_value(); }
  const std::optional<core::Error>& error() const { return error_; }
  std::uint64_t bytes_written() const { return file_bytes_ + buffer_.size(); }
  std::uint64_t frames() const { return footer_.frame_count(); }
  std::uint64_t syncs() const { return syncs_; }

 private:
  ClipWriter(FileSystem& fs, std::unique_ptr<FileSink> sink, std::string dir, std::string name,
             ClipWriterOptions options);
  // timed = false: the chunk does not move the footer's first_ns / last_ns (a start-up copy).
  core::Status append(ChunkType type, const google::protobuf::MessageLite& message, core::Nanos t_ns,
                      core::Nanos now_ns, bool timed = true);
  core::Status after_append(ChunkType type, std::uint64_t offset, core::Nanos t_ns, core::Nanos now_ns);
  core::Status flush(bool sync, core::Nanos now_ns);
  core::Status write_footer(const v1::ClipFooter& footer, core::Nanos now_ns);
  core::Status fail(const core::Error& cause);
  void note_time(core::Nanos t_ns);

  FileSystem& fs_;
  std::unique_ptr<FileSink> sink_;
  std::string dir_, name_, partial_path_, final_path_;
  ClipWriterOptions options_;
  std::vector<std::uint8_t> buffer_;
  std::string scratch_;
  std::uint64_t file_bytes_ = 0;       // bytes handed to the kernel, all whole chunks
  std::uint64_t synced_bytes_ = 0;
  core::Nanos last_sync_ns_ = 0;
  core::Nanos last_write_ns_ = 0;
  std::uint64_t syncs_ = 0;
  bool have_time_ = false;
  bool finished_ = false;
  bool sealed_failed_ = false;         // the file is at final_path_ (a FAILED footer, or a footer whose
                                       // directory fsync then failed)
  bool finished_renamed_ = false;      // ... the latter: finish()'s own footer, renamed before the fsync failed
  std::optional<std::uint64_t> footer_at_;  // where finish()'s footer starts, once it is being written
  v1::ClipFooter footer_;
  v1::ClipFooter committed_;           // footer_ as of the bytes handed to the kernel (for a failed seal)
  std::optional<core::Error> error_;
};

}  // namespace graspd::recorder
