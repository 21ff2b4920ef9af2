#pragma once
// ZeroedArray<T>: n value-initialised T whose memory becomes resident only where it is written.
// The pages come straight from the kernel (anonymous mmap: zero-filled on first touch), where a
// std::vector<T>(n) writes every element at once. For the symmetric force loop's shares
// (sim/force_loop.hpp): one array of N per work block, of which a block writes only the particles
// its pairs reach, and the receiving loop resets what it reads, so the untouched pages stay zero
// and unmapped (GIZMO's Sod at 73 728 particles: 8 x 8.8 MB written in full before). What the
// blocks reach changes with the active set and the tree order: release_pages() returns the pages
// when it does, or over a run every page would have been touched once and stay resident.
#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace arena {

template <class T>
class ZeroedArray {
  // All-zero bytes are a value-initialised T, and T needs no constructor to exist (an aggregate
  // or another implicit-lifetime type).
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  ZeroedArray() = default;
  explicit ZeroedArray(std::size_t n) : bytes_(n * sizeof(T)) {
    if (n == 0) return;
    void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<T*>(p);
  }
  ZeroedArray(ZeroedArray&& o) noexcept : data_(std::exchange(o.data_, nullptr)), bytes_(std::exchange(o.bytes_, 0)) {}
  ZeroedArray& operator=(ZeroedArray&& o) noexcept {
    std::swap(data_, o.data_), std::swap(bytes_, o.bytes_);
    return *this;
  }
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  ~ZeroedArray() {
    if (data_) munmap(data_, bytes_);
  }

  // Every element zero again and no page resident (the kernel drops them; the next write to a
  // page maps a fresh zero page). Private anonymous memory guarantees the zeros.
  void release_pages() {
    if (data_) madvise(data_, bytes_, MADV_DONTNEED);
  }

  T* data() { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  std::size_t size() const { return bytes_ / sizeof(T); }

 private:
  T* data_ = nullptr;
  std::size_t bytes_ = 0;
};

}  // namespace arena
