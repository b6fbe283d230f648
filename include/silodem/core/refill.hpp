#pragma once
// A list rebuilt now and then (the contact lists at each rebuild) filled with n copies of a value.
// std::vector::assign and resize grow by making the new storage while the old is still held, so a list
// of millions briefly takes both; here the old storage goes first when it is too small.
#include <cstddef>
#include <type_traits>
#include <vector>

namespace silodem {

// Empties a list and gives its storage back (clear() keeps it).
template <class T>
void release(std::vector<T>& list) {
  std::vector<T>().swap(list);
}

// Set by the silodem program's allocator (src/app/allocation.cpp): maps the pages of fresh storage about
// to be written whole in one call, not a fault a page. Code built without that allocator (most tests)
// faults them in as it writes.
inline void (*aboutToWriteHook)(void* start, std::size_t bytes) = nullptr;

template <class T>
void refill(std::vector<T>& list, std::size_t n, const std::type_identity_t<T>& value) {
  if (n > list.capacity()) {
    release(list);
    list.reserve(n);
    if (aboutToWriteHook != nullptr) aboutToWriteHook(list.data(), n * sizeof(T));
  }
  list.assign(n, value);
}

}  // namespace silodem
