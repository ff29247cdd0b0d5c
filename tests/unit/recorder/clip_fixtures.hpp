// Test fixtures for the recorder: synthetic clip records, temp dirs, and a FileSystem that injects errors.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "graspd/v1/clip.pb.h"
#include "recorder/file_sink.hpp"

namespace graspd::recorder::testing {

v1::ClipHeader make_header(const std::string& name, std::int64_t start_ns);
// A fused frame whose every value is a function of i, so a reader can check it came back whole.
v1::ClipFrame make_frame(std::uint64_t i, std::int64_t t_ns);
// One raw chunk as a driver's tap hands it over: device, direction, host time and the bytes.
v1::RawChunk raw_chunk(v1::ClipDevice device, v1::RawDirection dir, std::int64_t host_ns, const std::string& data);
// A device→host chunk whose bytes are a function of i.
v1::RawChunk make_raw(v1::ClipDevice device, std::uint64_t i, std::int64_t host_ns);
v1::TrialEvent make_event(v1::TrialEventKind kind, std::int64_t host_ns, const std::string& text);

// Bytes of a small final clip (header, 3 raw, 4 frames, 2 events, footer) built with ClipWriter in a temp dir.
std::vector<std::uint8_t> small_clip_bytes();

// A fresh directory under /tmp, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

bool file_exists(const std::string& path);
std::vector<std::string> list_dir(const std::string& dir);  // sorted names

// Real files (PosixFileSystem) with a byte budget shared by every file: a write that would pass the budget
// writes what fits and fails with ENOSPC, as a full disk does; truncating a file returns its bytes. Syncs can be
// made to fail with EIO, and renames to fail with EIO. Removing a file does not return its bytes.
class FaultyFileSystem final : public FileSystem {
 public:
  explicit FaultyFileSystem(std::uint64_t budget_bytes) : budget_(budget_bytes) {}
  core::Result<std::unique_ptr<FileSink>> create(const std::string& path) override;
  core::Status rename(const std::string& from, const std::string& to) override;
  core::Status sync_dir(const std::string& dir) override;
  core::Status remove(const std::string& path) override;

  bool fail_sync = false;      // fsync fails with EIO
  bool fail_rename = false;    // rename fails with EIO
  bool full_is_sticky = false; // once a write hit the budget, every later write fails even after a truncate
  bool full_once = false;      // one ENOSPC, then the budget is lifted (someone freed space)
  std::uint64_t used() const { return used_; }
  std::uint64_t syncs() const { return syncs_; }
  std::uint64_t& used_ref() { return used_; }
  bool hit_full() const { return hit_full_; }
  void set_hit_full() {
    hit_full_ = true;
    if (full_once) budget_ = ~std::uint64_t{0};
  }
  std::uint64_t budget_bytes() const { return budget_; }
  void count_sync() { ++syncs_; }

 private:
  std::uint64_t budget_;
  std::uint64_t used_ = 0;
  std::uint64_t syncs_ = 0;
  bool hit_full_ = false;
};

}  // namespace graspd::recorder::testing
