// For tests that need a subject: a subject file of tests/fixtures/subjects/ by name, and the subject it holds.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "core/subject.hpp"

namespace graspd::testing {

inline std::string fixture_subject_path(const std::string& name) {
  return std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/" + name;
}

// The subject in tests/fixtures/subjects/<name>. A file that does not load fails the test with the loader's
// message (naming the file and key) and gives a default Subject, so the test goes on to report what else fails.
inline core::Subject load_fixture_subject(const std::string& name) {
  auto s = core::load_subject(fixture_subject_path(name));
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? *s : core::Subject{};
}

}  // namespace graspd::testing
