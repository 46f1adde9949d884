#include "qbal/large_pages.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <memory>
#include <numeric>
#include <vector>

namespace {

// whole_pages only computes with the address; these are never dereferenced.
void* at(std::uintptr_t address) { return reinterpret_cast<void*>(address); }
std::uintptr_t address(const std::byte* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(LargePages, WholePagesRoundTheStartUpAndTheEndDown) {
  const qbal::PageSpan span = qbal::whole_pages(at(0x10001), 0x3000, 0x1000);
  EXPECT_EQ(address(span.begin), 0x11000u);
  EXPECT_EQ(span.bytes, 0x2000u);  // 0x11000..0x13000; the end 0x13001 rounds down
}

TEST(LargePages, AnAlignedRangeIsItsOwnWholePages) {
  const qbal::PageSpan span = qbal::whole_pages(at(0x200000), 0x400000, 0x1000);
  EXPECT_EQ(address(span.begin), 0x200000u);
  EXPECT_EQ(span.bytes, 0x400000u);
}

TEST(LargePages, NoWholePageInsideGivesAnEmptySpan) {
  EXPECT_EQ(qbal::whole_pages(at(0x10001), 0x1000, 0x1000).bytes, 0u);  // 0x10001..0x11001
  EXPECT_EQ(qbal::whole_pages(at(0x10010), 0x20, 0x1000).bytes, 0u);
  EXPECT_EQ(qbal::whole_pages(at(0x10000), 0, 0x1000).bytes, 0u);
  EXPECT_EQ(qbal::whole_pages(nullptr, 0x10000, 0x1000).bytes, 0u);
}

TEST(LargePages, AdviceLeavesTheMemoryAsItWas) {
  // Advice on an unaligned, a small and an empty range: memory that is written and read back alike.
  constexpr std::size_t count = std::size_t{3} << 20;
  std::vector<std::uint32_t> values;
  values.reserve(count);
  qbal::prefer_large_pages(reinterpret_cast<std::byte*>(values.data()) + 1, count * sizeof(std::uint32_t) - 1);
  values.resize(count);
  std::iota(values.begin(), values.end(), 7u);
  qbal::prefer_large_pages(values.data(), 100);
  qbal::prefer_large_pages(nullptr, 0);
  qbal::prefer_large_pages(values.data(), count * sizeof(std::uint32_t));  // on touched memory, too
  for (std::size_t k = 0; k < count; k += 4099) ASSERT_EQ(values[k], 7u + k);
  EXPECT_EQ(values.back(), 7u + (count - 1));
}

}  // namespace
