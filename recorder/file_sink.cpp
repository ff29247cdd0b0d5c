// PosixFileSystem and the small whole-file helpers of the recorder.
#include "recorder/file_sink.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include <fmt/format.h>

namespace graspd::recorder {
namespace {

core::Error os_error(const std::string& step, const std::string& path, int err) {
  return core::make_error(fmt::format("{} {}: {}", step, path, errno_text(err)), err);
}

class PosixFileSink final : public FileSink {
 public:
  PosixFileSink(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  ~PosixFileSink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  PosixFileSink(const PosixFileSink&) = delete;
  PosixFileSink& operator=(const PosixFileSink&) = delete;

  const std::string& path() const override { return path_; }

  core::Status write(std::span<const std::uint8_t> bytes) override {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return os_error(fmt::format("write of {} bytes to", bytes.size() - done), path_, errno);
      if (n == 0) return os_error("write returned 0 for", path_, EIO);
      done += static_cast<std::size_t>(n);
    }
    return core::ok_status();
  }

  core::Status sync() override {
    if (::fsync(fd_) != 0) return os_error("fsync", path_, errno);
    return core::ok_status();
  }

  core::Status truncate(std::uint64_t size) override {
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) return os_error("ftruncate", path_, errno);
    if (::lseek(fd_, static_cast<off_t>(size), SEEK_SET) < 0) return os_error("lseek", path_, errno);
    return core::ok_status();
  }

  core::Status close() override {
    if (fd_ < 0) return core::ok_status();
    const int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) return os_error("close", path_, errno);
    return core::ok_status();
  }

 private:
  std::string path_;
  int fd_;
};

}  // namespace

std::string errno_text(int err) {
  const char* name = strerrorname_np(err);
  return fmt::format("{} ({})", std::strerror(err), name != nullptr ? name : fmt::format("errno {}", err));
}

std::string parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

PosixFileSystem& PosixFileSystem::instance() {
  static PosixFileSystem fs;
  return fs;
}

core::Result<std::unique_ptr<FileSink>> PosixFileSystem::create(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return os_error("create", path, errno);
  return std::unique_ptr<FileSink>(std::make_unique<PosixFileSink>(path, fd));
}

core::Status PosixFileSystem::rename(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) return os_error("rename to " + to + " from", from, errno);
  return core::ok_status();
}

core::Status PosixFileSystem::sync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return os_error("open directory", dir, errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return os_error("fsync directory", dir, err);
  return core::ok_status();
}

core::Status PosixFileSystem::remove(const std::string& path) {
  if (::unlink(path.c_str()) != 0) return os_error("remove", path, errno);
  return core::ok_status();
}

core::Status write_file_atomically(FileSystem& fs, const std::string& path, std::span<const std::uint8_t> bytes) {
  const std::string tmp = path + ".tmp";
  auto sink = fs.create(tmp);
  if (!sink) return sink.error();
  core::Status st = (*sink)->write(bytes);
  if (st) st = (*sink)->sync();
  if (st) st = (*sink)->close();
  if (st) st = fs.rename(tmp, path);
  if (!st) {
    (void)fs.remove(tmp);  // best effort: never leave a half-written temp file behind
    return st;
  }
  return fs.sync_dir(parent_dir(path));
}

core::Result<std::vector<std::uint8_t>> read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(fmt::format("open {}: {}", path, errno_text(errno)), errno);
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return core::make_error(fmt::format("read {}: {}", path, errno_text(EIO)), EIO);
  return data;
}

}  // namespace graspd::recorder
