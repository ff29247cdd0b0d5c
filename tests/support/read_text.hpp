// For tests that look at a file's contents (fixtures, what a command wrote): the whole file as one string.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace graspd::testing {

// Every byte of the file, unchanged; "" when it cannot be opened.
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace graspd::testing
