// Counting every allocation of a test executable: malloc is interposed (operator new calls
// malloc) and counted while g_counting is set. Include in ONE source file of a test
// executable only (it defines malloc); tests/test_<name>.cpp are one file each.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

extern "C" void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier): glibc's own

namespace {
// Global by necessity: malloc() below has no other way to reach them.
std::atomic<bool> g_counting{false};  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
std::atomic<long> g_mallocs{0};       // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
}  // namespace

// Every allocation of the process goes through here (operator new calls malloc).
extern "C" void* malloc(std::size_t size) {  // NOLINT(readability-inconsistent-declaration-parameter-name)
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

namespace {
/// Fails the test unless an allocation made now is counted (the interposer is in place).
inline void expect_counter_works() {
  const long before = g_mallocs.load();
  g_counting = true;
  auto probe = std::make_unique<std::vector<double>>(1000);
  g_counting = false;
  EXPECT_GT(g_mallocs.load(), before) << "malloc is not interposed: the no-allocation test proves nothing";
  EXPECT_EQ(probe->size(), 1000u);
}
}  // namespace
