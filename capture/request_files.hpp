// The one way graspd opens a file that a request names (load_tree.path, session_start.subject, and any later
// field that names a file): opened with O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC (a FIFO or a device cannot
// block the open, a symlink as the last component is refused), fstat must say a regular file, and its size must be
// within the cap of its kind; reading goes through the same descriptor, never past the size fstat gave. Called on
// graspd's control thread only (Server runs control requests there), never on a thread that serves clients or
// devices.
//
// What an error tells the client: a file graspd could not open or that is not a regular file gets one message
// for every reason ("no regular file graspd may read there"), so a client learns no more about the file system
// than a load it may ask for anyway would show; graspd's log says the real reason (errno, the file's type) for
// the operator. A regular file graspd has opened may be named as too large (with its size) or as not being a file
// of its kind, as loading it would show.
//
// Caps: a tree 4 GiB (a 1M-tag tree is about 600 MB), a subject file 1 MiB (a subject file is about 1.5 KiB).
#pragma once

#include <cstdint>
#include <string>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::capture {

enum class RequestFileKind { tree, subject };

inline constexpr std::uint64_t kMaxTreeFileBytes = 4ull << 30;
inline constexpr std::uint64_t kMaxSubjectFileBytes = 1ull << 20;

std::uint64_t request_file_cap(RequestFileKind kind);
const char* to_string(RequestFileKind kind);

// An open, checked file; closes its descriptor when destroyed unless release()d.
class RequestFile {
 public:
  RequestFile() = default;
  RequestFile(int fd, std::uint64_t size) : fd_(fd), size_(size) {}
  RequestFile(RequestFile&& o) noexcept : fd_(o.fd_), size_(o.size_) { o.fd_ = -1; }
  RequestFile& operator=(RequestFile&& o) noexcept;
  RequestFile(const RequestFile&) = delete;
  RequestFile& operator=(const RequestFile&) = delete;
  ~RequestFile();

  int fd() const { return fd_; }
  std::uint64_t size() const { return size_; }
  int release();  // the caller owns the descriptor now

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// Opens `path` (named by request field `field`, e.g. "load_tree.path") as a file of `kind`. Errors begin with the
// field and the path.
core::Result<RequestFile> open_request_file(const std::string& field, const std::string& path, RequestFileKind kind);
// Opens it as above and reads it whole (at most its kind's cap).
core::Result<std::string> read_request_file(const std::string& field, const std::string& path, RequestFileKind kind);

// A move tree named by load_tree.path, opened as above and loaded with every section verified.
core::Result<matcher::MoveTree> load_request_tree(const std::string& path);
// A subject file named by a request field (session_start.subject), read as above and parsed.
core::Result<core::Subject> load_request_subject(const std::string& field, const std::string& path);

}  // namespace graspd::capture
