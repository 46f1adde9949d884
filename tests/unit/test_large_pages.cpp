#include "large_pages.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <sys/mman.h>
#include <unistd.h>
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

// The VmFlags of the mapping that holds `address`, from /proc/self/smaps ("rd wr mr mw me ac hg").
std::string vm_flags_at(std::uintptr_t address) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-' && line.find(':') > line.find(' ')) {
      inside = lo <= address && address < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line.substr(8) + " ";
    }
  }
  return {};
}

bool kernel_has_large_pages() { return std::filesystem::exists("/sys/kernel/mm/transparent_hugepage/enabled"); }

// An anonymous mapping of its own, so that the flags seen are this test's advice and nobody else's.
struct OwnMapping {
  explicit OwnMapping(std::size_t size)
      : bytes(size), data(::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0)) {}
  ~OwnMapping() {
    if (data != MAP_FAILED) ::munmap(data, bytes);
  }
  OwnMapping(const OwnMapping&) = delete;
  OwnMapping& operator=(const OwnMapping&) = delete;
  std::uintptr_t address(std::size_t offset) const { return reinterpret_cast<std::uintptr_t>(data) + offset; }
  std::size_t bytes;
  void* data;
};

TEST(LargePages, TheAdviceMarksTheMappingForLargePages) {
  if (!kernel_has_large_pages()) GTEST_SKIP() << "this kernel has no transparent huge pages";
  const OwnMapping mapping(std::size_t{8} << 20);
  ASSERT_NE(mapping.data, MAP_FAILED);
  if (vm_flags_at(mapping.address(0)).empty()) GTEST_SKIP() << "no VmFlags in /proc/self/smaps here";
  EXPECT_EQ(vm_flags_at(mapping.address(0)).find(" hg "), std::string::npos) << vm_flags_at(mapping.address(0));
  qbal::prefer_large_pages(mapping.data, mapping.bytes);
  const std::uintptr_t middle = mapping.address(mapping.bytes / 2);
  EXPECT_NE(vm_flags_at(middle).find(" hg "), std::string::npos) << vm_flags_at(middle);
}

TEST(LargePages, ARangeUnderALargePageIsLeftAlone) {
  if (!kernel_has_large_pages()) GTEST_SKIP() << "this kernel has no transparent huge pages";
  const OwnMapping mapping(std::size_t{1} << 20);
  ASSERT_NE(mapping.data, MAP_FAILED);
  qbal::prefer_large_pages(mapping.data, mapping.bytes);
  EXPECT_EQ(vm_flags_at(mapping.address(0)).find(" hg "), std::string::npos) << vm_flags_at(mapping.address(0));
}

}  // namespace
