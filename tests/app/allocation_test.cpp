// How the silodem program takes memory for large arrays (src/app/allocation.cpp): a block of 2 MiB or
// more has a mapping of its own, given back when freed, even after a larger block was freed; a vector
// of 64 MiB, once written, lies on huge pages (AnonHugePages in /proc/self/smaps), where the kernel
// offers them; a small one does not.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

// kB on huge pages in the mapping that holds `address`.
long hugePagesAround(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const auto at = reinterpret_cast<std::uintptr_t>(address);
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    std::uintptr_t from = 0, to = 0;
    char dash = 0;
    std::istringstream header(line);
    if (header >> std::hex >> from >> dash >> to && dash == '-') {
      inside = from <= at && at < to;
      continue;
    }
    if (inside && line.rfind("AnonHugePages:", 0) == 0) return std::stol(line.substr(14));
  }
  return -1;
}

std::string transparentHugePages() {
  std::ifstream setting("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string value;
  std::getline(setting, value);
  return value;
}

TEST(Allocation, LargeBlocksAreGivenBackWhenFreed) {
  // glibc by itself would now keep blocks up to 16 MiB in its heap, resident once freed.
  { std::vector<char> freed(16u << 20, 1); }
  const struct mallinfo2 before = mallinfo2();
  {
    std::vector<char> block(3u << 20, 1);
    EXPECT_EQ(mallinfo2().hblks, before.hblks + 1) << "3 MiB in a mapping of its own";
    EXPECT_GE(mallinfo2().hblkhd, before.hblkhd + block.size());
  }
  EXPECT_EQ(mallinfo2().hblkhd, before.hblkhd) << "the mapping given back";
}

TEST(Allocation, LargeArraysLieOnHugePages) {
  const std::string setting = transparentHugePages();
  if (setting.empty() || setting.find("[never]") != std::string::npos)
    GTEST_SKIP() << "this kernel offers no transparent huge pages (" << setting << ")";
  std::vector<double> large(8u << 20, 1.0);  // 64 MiB, written
  EXPECT_GE(hugePagesAround(large.data() + large.size() / 2), 32 * 1024) << "kB on huge pages, of 65536";
  std::vector<double> small(1u << 16, 1.0);  // 512 KiB: left to the usual pages
  EXPECT_EQ(hugePagesAround(small.data()), 0);
}

}  // namespace
