#pragma once
// While the steps run, the silodem program's allocator (src/app/allocation.cpp) keeps freed blocks of
// 2 MiB or more for the next such request: a rebuild frees its lists and asks for as much again moments
// later. Between advances (output, checkpoints, the timeline's actions) it keeps none, as HDF5 and MPI
// allocate past it, with malloc, and kept blocks would sit beside that memory and raise the peak. Code
// built without that allocator (the tests) keeps nothing.
namespace silodem {

inline void (*keepFreedBlocksHook)(bool keep) = nullptr;  // set by the allocator before main

class KeepingFreedBlocks {
 public:
  KeepingFreedBlocks() { set(true); }
  ~KeepingFreedBlocks() { set(false); }  // gives back the blocks kept
  KeepingFreedBlocks(const KeepingFreedBlocks&) = delete;
  KeepingFreedBlocks& operator=(const KeepingFreedBlocks&) = delete;

 private:
  static void set(bool keep) {
    if (keepFreedBlocksHook != nullptr) keepFreedBlocksHook(keep);
  }
};

}  // namespace silodem
