// How the silodem program takes memory for large arrays (src/app/allocation.cpp): a block of 2 MiB or
// more has a mapping of its own, given back when freed, even after a larger block was freed; while the
// steps run, a freed one is kept for the next large request it can hold, with its pages past that
// request given back, and given back itself at a request it cannot hold and when the steps end; a
// vector of 64 MiB, once written, lies on huge pages (AnonHugePages in /proc/self/smaps), where the
// kernel offers them; a small one does not; a large list about to be refilled has the pages it will
// write mapped at once, and no others.
#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "silodem/core/kept_blocks.hpp"
#include "silodem/core/refill.hpp"

namespace {

// A field of /proc/self/smaps ("AnonHugePages:", "Rss:"), in kB, for the mapping that holds `address`.
long mappingField(const void* address, const std::string& field) {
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
    if (inside && line.rfind(field, 0) == 0) return std::stol(line.substr(field.size()));
  }
  return -1;
}

// kB resident of the pages that hold [start, start + bytes) (mincore).
long residentKb(const void* start, std::size_t bytes) {
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto from = reinterpret_cast<std::uintptr_t>(start) & ~(page - 1);
  const auto to = (reinterpret_cast<std::uintptr_t>(start) + bytes + page - 1) & ~(page - 1);
  std::vector<unsigned char> resident((to - from) / page);
  if (mincore(reinterpret_cast<void*>(from), to - from, resident.data()) != 0) return -1;
  long pages = 0;
  for (unsigned char r : resident) pages += r & 1;
  return pages * static_cast<long>(page / 1024);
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

TEST(Allocation, WhileTheStepsRunAFreedLargeBlockServesTheNextLargeRequest) {
  const silodem::KeepingFreedBlocks keeping;
  { std::vector<unsigned char> list(12u << 20, 7); }
  // Not written: a fresh mapping would read zeros, the kept block what the list left in it.
  const std::unique_ptr<unsigned char[]> next(new unsigned char[5u << 20]);
  EXPECT_EQ(next[0], 7) << "the freed block again, its pages resident";
  // Its pages past the 5 MiB asked for went back: at most a page more (the block's header).
  EXPECT_LE(mappingField(next.get(), "Rss:"), 5 * 1024 + 4) << "kB resident in the block";
}

TEST(Allocation, KeptBlocksAreGivenBackAtARequestTheyCannotHold) {
  const silodem::KeepingFreedBlocks keeping;
  { std::vector<char> freed(16u << 20, 1); }
  const struct mallinfo2 kept = mallinfo2();
  std::vector<char> larger(24u << 20, 1);
  EXPECT_EQ(mallinfo2().hblks, kept.hblks) << "the kept block given back as the larger one is mapped";
  EXPECT_LT(mallinfo2().hblkhd, kept.hblkhd + larger.size()) << "bytes mapped: not both blocks";
}

TEST(Allocation, KeptBlocksAreGivenBackWhenTheStepsEnd) {
  struct mallinfo2 kept{};
  {
    const silodem::KeepingFreedBlocks keeping;
    { std::vector<char> freed(16u << 20, 1); }
    kept = mallinfo2();
  }
  EXPECT_EQ(mallinfo2().hblks, kept.hblks - 1);
  EXPECT_LE(mallinfo2().hblkhd + (16u << 20), kept.hblkhd) << "bytes mapped";
}

TEST(Allocation, LargeArraysLieOnHugePages) {
  const std::string setting = transparentHugePages();
  if (setting.empty() || setting.find("[never]") != std::string::npos)
    GTEST_SKIP() << "this kernel offers no transparent huge pages (" << setting << ")";
  std::vector<double> large(8u << 20, 1.0);  // 64 MiB, written
  EXPECT_GE(mappingField(large.data() + large.size() / 2, "AnonHugePages:"), 32 * 1024) << "kB on huge pages, of 65536";
  std::vector<double> small(1u << 16, 1.0);  // 512 KiB: left to the usual pages
  EXPECT_EQ(mappingField(small.data(), "AnonHugePages:"), 0);
}

TEST(Allocation, PagesAboutToBeWrittenAreMappedAtOnce) {
  ASSERT_NE(silodem::aboutToWriteHook, nullptr) << "set by the program's allocator";
  constexpr std::size_t mib = 1u << 20;
  const std::unique_ptr<unsigned char[]> block(new unsigned char[16 * mib]);  // fresh: nothing kept
  EXPECT_LE(residentKb(block.get(), 16 * mib), 4) << "kB resident before: the header's page";
  silodem::aboutToWriteHook(block.get(), 8 * mib);
  // The pages written, as writing them would map them: whole huge pages where the block lies on them.
  const long resident = residentKb(block.get(), 16 * mib);
  EXPECT_GE(resident, 8 * 1024) << "kB resident after mapping 8 MiB";
  EXPECT_LE(resident, 10 * 1024 + 4) << "kB: at most a huge page past the 8 MiB";
}

}  // namespace
