// open_request_file / read_request_file: a file named in a request, opened without blocking and checked.
#include "capture/request_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "capture/request_limits.hpp"

namespace graspd::capture {

std::uint64_t request_file_cap(RequestFileKind kind) {
  return kind == RequestFileKind::tree ? kMaxTreeFileBytes : kMaxSubjectFileBytes;
}

const char* to_string(RequestFileKind kind) { return kind == RequestFileKind::tree ? "tree" : "subject"; }

RequestFile& RequestFile::operator=(RequestFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    size_ = o.size_;
    o.fd_ = -1;
  }
  return *this;
}

RequestFile::~RequestFile() {
  if (fd_ >= 0) ::close(fd_);
}

int RequestFile::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

namespace {

const char* type_name(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symlink";
  return "not a regular file";
}

// The one answer for every file graspd will not read, whatever the reason (logged for the operator).
core::Error unreadable(const std::string& field, const std::string& path, RequestFileKind kind,
                       const std::string& reason) {
  spdlog::info("{}: {}: refused: {}", field, path, reason);
  return core::make_error(fmt::format("{}: '{}': no regular file graspd may read there (a {} file is opened as a "
                                      "regular file, not through a symlink; graspd's log says why)",
                                      field, path, to_string(kind)));
}

}  // namespace

core::Result<RequestFile> open_request_file(const std::string& field, const std::string& path, RequestFileKind kind) {
  if (path.empty()) return core::make_error(field + ": required");
  if (path.size() > kMaxPathBytes) {
    return core::make_error(fmt::format("{}: {} bytes, over the {}-byte cap", field, path.size(), kMaxPathBytes));
  }
  if (path.find('\0') != std::string::npos) return core::make_error(field + ": a path may not contain NUL");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    return unreadable(field, path, kind, err == ELOOP ? "a symlink (O_NOFOLLOW)" : std::strerror(err));
  }
  RequestFile file(fd, 0);
  struct stat st {};
  if (::fstat(fd, &st) != 0) return unreadable(field, path, kind, std::string("fstat: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return unreadable(field, path, kind, type_name(st.st_mode));
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > request_file_cap(kind)) {
    return core::make_error(fmt::format("{}: '{}': {} bytes, over the {}-byte cap for a {} file", field, path, size,
                                        request_file_cap(kind), to_string(kind)));
  }
  // Reads are blocking from here: a regular file's reads do not wait on another process.
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) (void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return RequestFile(file.release(), size);
}

core::Result<std::string> read_request_file(const std::string& field, const std::string& path, RequestFileKind kind) {
  auto file = open_request_file(field, path, kind);
  if (!file) return file.error();
  std::string text(static_cast<std::size_t>(file->size()), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(file->fd(), text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return unreadable(field, path, kind, std::string("read: ") + std::strerror(errno));
    if (n == 0) break;  // shorter now than fstat said: read what is there
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

core::Result<matcher::MoveTree> load_request_tree(const std::string& path) {
  const std::string field = "load_tree.path";
  auto file = open_request_file(field, path, RequestFileKind::tree);
  if (!file) return file.error();
  auto tree = matcher::MoveTree::load_fd(file->release(), path, matcher::Verify::full);
  if (!tree) return core::make_error(field + ": " + tree.error().message);
  return tree;
}

core::Result<core::Subject> load_request_subject(const std::string& field, const std::string& path) {
  auto text = read_request_file(field, path, RequestFileKind::subject);
  if (!text) return text.error();
  auto subject = core::parse_subject(*text, path);
  if (!subject) return core::make_error(field + ": " + subject.error().message);
  return subject;
}

}  // namespace graspd::capture
