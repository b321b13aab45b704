#pragma once
// DDS tests start participants only inside a network namespace that has nothing but lo (ctest runs
// them through tests/netns-run), so discovery can never reach a real interface.

#include <filesystem>

#include <gtest/gtest.h>

namespace cairn::testing {

inline bool only_loopback() {
  for (const auto& e : std::filesystem::directory_iterator("/sys/class/net")) {
    if (e.path().filename() != "lo") return false;
  }
  return true;
}

}  // namespace cairn::testing

// Skips the test unless it runs in such a namespace.
#define REQUIRE_LOOPBACK_NAMESPACE()                                                               \
  if (!::cairn::testing::only_loopback())                                                          \
  GTEST_SKIP() << "DDS tests run only in a network namespace with just lo (ctest runs them through " \
                  "tests/netns-run)"
