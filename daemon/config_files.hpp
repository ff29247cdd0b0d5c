// What --check-config checks beyond the TOML: the files the configuration names, read as graspd would read them at
// start (the subject parsed, the tree loaded with every section verified) and the clips directory's use (it
// exists or can be made, and the user running the check may write in it: run it as the service's user, since
// systemd's StateDirectory= and ReadWritePaths= are not seen from here). Each problem names its key, the path and
// the reason.
#pragma once

#include <string>
#include <vector>

#include "daemon/config.hpp"

namespace graspd::daemon {

struct ConfigFileCheck {
  std::vector<std::string> errors;    // graspd would not start with these (files.subject, files.tree)
  std::vector<std::string> warnings;  // graspd starts, but a session could not be recorded (recorder.clips_dir)
  std::vector<std::string> checked;   // what was read and found good: "files.tree X: 100986 tags, version ..."
};

ConfigFileCheck check_config_files(const Config& config);

}  // namespace graspd::daemon
