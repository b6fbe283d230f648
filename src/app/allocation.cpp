// How the silodem program takes memory for large arrays; linked into the program only.
// - Each block of 2 MiB or more in a mapping of its own, given back to the kernel when freed. A rebuild
//   frees its lists and allocates them afresh; glibc's default raises its mapping threshold to the
//   largest block freed (up to 32 MiB), after which such lists come from the heap, and the freed ones
//   stay resident between the blocks around them: at 1,000,000 grains collapsing, 49 MiB of a peak of
//   502 (docs/benchmarks.md, "Blocks given back"). Smaller blocks stay in the heap, reused without the
//   kernel zeroing them again (a choice made before the trim threshold below was found, not measured
//   apart from it).
// - Blocks of 8 MiB or more on transparent huge pages, marked before they are touched: the kernel fills
//   a fresh mapping a page at a time, one fault each, which in a pour of 270,000 grains added half again
//   to every rebuild ("Rebuilds on huge pages"); on huge pages it faults once every 2 MiB. The kernel
//   decides (/sys/kernel/mm/transparent_hugepage: "always" or "madvise").
#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::uintptr_t hugePage = std::uintptr_t{2} << 20;
constexpr std::size_t mappedFrom = hugePage;
constexpr std::size_t onHugePagesFrom = 4 * hugePage;  // below, a block wastes too much of its pages

// Set before main, so that every list the program builds is mapped by the same rule. Fixing the mapping
// threshold also stops glibc moving its trim threshold with it (kept at 128 KiB, the heap's top was
// given back and faulted in again at every rebuild: box-settle 150,000 minor faults against 41,000):
// twice the mapping threshold, glibc's own rule.
[[maybe_unused]] const bool thresholdsFixed = mallopt(M_MMAP_THRESHOLD, static_cast<int>(mappedFrom)) == 1 &&
                                               mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * mappedFrom)) == 1;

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
