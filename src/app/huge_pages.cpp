// Large arrays on transparent huge pages. A rebuild frees its lists and allocates them afresh; blocks that
// large glibc maps from the kernel, which fills them a 4 KiB page at a time, one fault each: in a pour of
// 270,000 grains that added half again to every rebuild (docs/benchmarks.md, "Rebuilds on huge pages").
// Marked for huge pages before they are touched, such blocks fault once every 2 MiB. Linked into the
// silodem program only; the kernel decides (/sys/kernel/mm/transparent_hugepage: "always" or "madvise").
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::uintptr_t hugePage = std::uintptr_t{2} << 20;
constexpr std::size_t onHugePagesFrom = 4 * hugePage;  // below, a block wastes too much of its pages

void* allocate(std::size_t bytes) {
  void* block = std::malloc(bytes > 0 ? bytes : 1);
  if (block == nullptr) throw std::bad_alloc();
  if (bytes >= onHugePagesFrom) {  // the whole huge pages inside the block
    const auto begin = (reinterpret_cast<std::uintptr_t>(block) + hugePage - 1) & ~(hugePage - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(block) + bytes) & ~(hugePage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
  return block;
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void operator delete(void* block) noexcept { std::free(block); }
void operator delete[](void* block) noexcept { std::free(block); }
void operator delete(void* block, std::size_t) noexcept { std::free(block); }
void operator delete[](void* block, std::size_t) noexcept { std::free(block); }
