// 64-byte aligned storage: one cache line, one AVX-512 register.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace ff {

constexpr std::size_t cache_line = 64;

template <class T>
struct aligned_allocator {
  using value_type = T;
  aligned_allocator() = default;
  template <class U>
  aligned_allocator(const aligned_allocator<U>&) {}
  T* allocate(std::size_t n) {
    std::size_t bytes = (n * sizeof(T) + cache_line - 1) / cache_line * cache_line;
    void* p = std::aligned_alloc(cache_line, bytes == 0 ? cache_line : bytes);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  template <class U>
  bool operator==(const aligned_allocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const aligned_allocator<U>&) const {
    return false;
  }
};

template <class T>
using aligned_vector = std::vector<T, aligned_allocator<T>>;

}  // namespace ff
