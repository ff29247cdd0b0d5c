// The recorder's write seam: files it creates, renames and syncs go through FileSystem, so tests can inject
// ENOSPC or EIO at any byte. PosixFileSystem is the real one (open/write/fsync/rename, fsync of the directory).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace graspd::recorder {

// One file open for writing. Errors carry errno in Error::code and name the path and the step.
class FileSink {
 public:
  virtual ~FileSink() = default;
  virtual const std::string& path() const = 0;
  virtual core::Status write(std::span<const std::uint8_t> bytes) = 0;  // all bytes or an error
  virtual core::Status sync() = 0;                                      // fsync
  virtual core::Status truncate(std::uint64_t size) = 0;                // ftruncate + seek to the new end
  virtual core::Status close() = 0;
};

class FileSystem {
 public:
  virtual ~FileSystem() = default;
  // Creates (or truncates) a file for writing.
  virtual core::Result<std::unique_ptr<FileSink>> create(const std::string& path) = 0;
  virtual core::Status rename(const std::string& from, const std::string& to) = 0;
  virtual core::Status sync_dir(const std::string& dir) = 0;
  virtual core::Status remove(const std::string& path) = 0;
};

class PosixFileSystem final : public FileSystem {
 public:
  core::Result<std::unique_ptr<FileSink>> create(const std::string& path) override;
  core::Status rename(const std::string& from, const std::string& to) override;
  core::Status sync_dir(const std::string& dir) override;
  core::Status remove(const std::string& path) override;
  static PosixFileSystem& instance();
};

// "No space left on device (ENOSPC)": the errno's text and its symbolic name.
std::string errno_text(int err);

// Writes a whole small file atomically: <path>.tmp, fsync, rename over <path>, fsync of the directory.
core::Status write_file_atomically(FileSystem& fs, const std::string& path, std::span<const std::uint8_t> bytes);

// Reads a whole file; the error names the path.
core::Result<std::vector<std::uint8_t>> read_whole_file(const std::string& path);

// The directory part of a path ("." when there is none).
std::string parent_dir(const std::string& path);

}  // namespace graspd::recorder
