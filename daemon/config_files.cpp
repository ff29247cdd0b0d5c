// check_config_files: the subject, the tree and the clips directory, as serve() would meet them.
#include "daemon/config_files.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "core/subject.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::daemon {
namespace {

namespace fs = std::filesystem;

// Why graspd could not record into `dir` ("" when it could): it must be a directory graspd may write in, or be
// missing below one (graspd makes it at a session's start).
std::string clips_dir_problem(const std::string& dir) {
  std::error_code ec;
  fs::path p(dir);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) return "exists and is not a directory";
    if (::access(p.c_str(), W_OK | X_OK) != 0) {
      return fmt::format("not writable by uid {}: {}", ::getuid(), std::strerror(errno));
    }
    return "";
  }
  fs::path parent = p.parent_path();
  while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
  if (parent.empty()) return "does not exist, nor does any folder above it";
  if (!fs::is_directory(parent, ec)) return fmt::format("does not exist, and {} is not a directory", parent.string());
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    return fmt::format("does not exist, and uid {} cannot make it in {}: {} (under systemd, StateDirectory= makes "
                       "/var/lib/graspd when the service starts)",
                       ::getuid(), parent.string(), std::strerror(errno));
  }
  return "";
}

}  // namespace

ConfigFileCheck check_config_files(const Config& c) {
  ConfigFileCheck out;
  if (!c.subject_path.empty()) {
    if (auto s = core::load_subject(c.subject_path); !s) {
      out.errors.push_back("files.subject: " + s.error().message);  // the message starts with the path
    } else {
      out.checked.push_back(fmt::format("files.subject {}: subject {}", c.subject_path, s->id));
    }
    // The tree is loaded only with a subject (without one graspd warns that it is ignored).
    if (!c.tree_path.empty()) {
      auto t = matcher::MoveTree::load(c.tree_path, matcher::Verify::full);
      if (!t) {
        out.errors.push_back(fmt::format("files.tree {}: {}", c.tree_path, t.error().message));
      } else if (t->empty()) {
        out.errors.push_back(fmt::format("files.tree {}: the tree has no tags", c.tree_path));
      } else {
        out.checked.push_back(fmt::format("files.tree {}: {} tags, version {}, every section verified", c.tree_path,
                                          t->size(), t->version_hex()));
      }
    }
  }
  if (const std::string why = clips_dir_problem(c.clips_dir); !why.empty()) {
    out.warnings.push_back(fmt::format("recorder.clips_dir {}: {}; graspd starts, but no session can be recorded",
                                       c.clips_dir, why));
  }
  return out;
}

}  // namespace graspd::daemon
