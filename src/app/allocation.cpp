// How the silodem program takes memory for large arrays; linked into the program only.
// - Each block of 2 MiB or more in a mapping of its own, given back to the kernel when freed (while the
//   steps run, when the next large request does not take it: the last point below). A rebuild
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
// - A freed block of 2 MiB or more is kept, resident, for the next request of 2 MiB or more that it can
//   hold (the smallest such kept block), and its pages past the request go back at once: a rebuild frees
//   its pair actions and springs and moments later asks for blocks of about their sizes, which the
//   kernel would otherwise zero again a page at a time (silo-1m's pour, its first second on one rank:
//   1,150,000 faults, 6 % of the run in the kernel). Any large request gives back every kept block it
//   does not take, so kept blocks never sit beside fresh ones, and blocks are kept only while the steps
//   run (core/kept_blocks.hpp: HDF5 and MPI allocate past this): the peak stays. A fresh large block is
//   mapped an eighth longer than asked, so that a list grown a little fits in it next time; the kernel
//   gives pages only as they are touched, so the margin takes no memory.
// - A fresh large block that a list is about to fill whole (core/refill.hpp) has those pages mapped in one
//   call: in this virtual machine faults are dear (a pour onto 200,000 grains: some 1,500 a rebuild, the
//   kernel 4.9 % of the run; "Pages mapped before they are filled"). Only the pages to be written: the
//   peak stays.
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <new>
#include <utility>

#include "silodem/core/kept_blocks.hpp"
#include "silodem/core/refill.hpp"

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

// Freed large blocks waiting for a request they can hold (a rebuild frees two or three at a time).
class KeptBlocks {
 public:
  // A kept block for `bytes` (its pages past them given back), or nullptr; every other kept block is
  // given back either way.
  void* take(std::size_t bytes) {
    const std::lock_guard hold(lock_);
    Block* smallest = nullptr;
    for (Block& kept : kept_)
      if (kept.start != nullptr && kept.size >= bytes && (smallest == nullptr || kept.size < smallest->size))
        smallest = &kept;
    Block found;
    if (smallest != nullptr) std::swap(found, *smallest);
    giveBackAll();
    if (found.start != nullptr) {
      const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
      const auto at = reinterpret_cast<std::uintptr_t>(found.start);
      const auto from = (at + bytes + page - 1) & ~(page - 1);
      const auto to = (at + found.size) & ~(page - 1);
      if (to > from) madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED);
    }
    return found.start;
  }
  // Nested: blocks are kept while any keeper lives; the last to go gives them back.
  void setKeeping(bool keep) {
    const std::lock_guard hold(lock_);
    keepers_ += keep ? 1 : -1;
    if (keepers_ <= 0) giveBackAll();
  }
  // Whether `block` (of `size` usable bytes) is kept; if not, the caller frees it.
  bool keep(void* block, std::size_t size) {
    const std::lock_guard hold(lock_);
    if (keepers_ <= 0) return false;
    for (Block& kept : kept_)
      if (kept.start == nullptr) {
        kept = Block{block, size};
        return true;
      }
    return false;
  }

 private:
  struct Block {
    void* start = nullptr;
    std::size_t size = 0;
  };
  void giveBackAll() {  // with the lock held
    for (Block& kept : kept_) {
      if (kept.start != nullptr) std::free(kept.start);
      kept = Block{};
    }
  }
  std::mutex lock_;
  int keepers_ = 0;
  std::array<Block, 4> kept_{};
};

KeptBlocks keptBlocks;

void mapBeforeWriting(void* start, std::size_t bytes) {
  if (bytes < mappedFrom) return;  // in the heap, mostly resident already
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<std::uintptr_t>(start) & ~(page - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(start) + bytes + page - 1) & ~(page - 1);
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);  // older kernels: faults as before
}
[[maybe_unused]] const bool keptBlocksHooked =
    (silodem::keepFreedBlocksHook = [](bool keep) { keptBlocks.setKeeping(keep); }, true);
[[maybe_unused]] const bool aboutToWriteHooked = (silodem::aboutToWriteHook = mapBeforeWriting, true);

void* allocate(std::size_t bytes) {
  if (bytes >= mappedFrom)
    if (void* kept = keptBlocks.take(bytes)) return kept;
  const bool large = bytes >= mappedFrom && bytes <= SIZE_MAX / 2;  // a larger request fails as asked
  void* block = std::malloc(large ? bytes + bytes / 8 : bytes > 0 ? bytes : 1);
  if (block == nullptr) throw std::bad_alloc();
  if (bytes >= onHugePagesFrom) {  // the whole huge pages inside the block
    const auto begin = (reinterpret_cast<std::uintptr_t>(block) + hugePage - 1) & ~(hugePage - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(block) + bytes) & ~(hugePage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
  return block;
}

void release(void* block) noexcept {
  if (block == nullptr) return;
  const std::size_t size = malloc_usable_size(block);
  if (size >= mappedFrom && keptBlocks.keep(block, size)) return;
  std::free(block);
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void operator delete(void* block) noexcept { release(block); }
void operator delete[](void* block) noexcept { release(block); }
void operator delete(void* block, std::size_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t) noexcept { release(block); }
