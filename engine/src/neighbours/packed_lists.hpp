#pragma once
// PackedLists: per particle i a list of particle indices j, written by several threads at once
// and read back in the order written. The Verlet lists (neighbour_lists.hpp) and the density
// loop's kept neighbours (kept_neighbours.hpp) are stored this way.
//
// Memory: an entry is the difference to the entry before it (to i for the first), in one byte
// when it is within +-63 and two within +-8191, else a marker byte and j's four bytes. Lists come
// in tree-walk order, runs of nearby indices from each leaf the walk hit, so most entries take one
// byte (a list of ~125 partners about 150 bytes, where 32-bit indices took 500). The bytes live
// in fixed blocks of 128 KB taken by each thread as it fills the last, so no list ever moves: a
// growing per-thread vector would copy itself at each doubling and for that moment hold its old
// and new storage at once (heaptrack, Sod 73 728 particles: 25 MB per thread for 9 MB of lists).
// Blocks are kept from one build to the next (the pages stay resident, no page faults); those a
// build did not use are freed at the next reset. The decoded entries are the indices written, in
// the order written, so no sum depends on the encoding.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <vector>

namespace arena {

// One particle's list: a forward range of partner indices, decoded on the fly.
class PackedList {
 public:
  static constexpr std::uint8_t two_bytes = 0x80, absolute = 0xC0;  // the first byte's tags
  static std::uint32_t unzigzag(std::uint32_t z) { return (z >> 1) ^ (0U - (z & 1U)); }
  // The entry at b, from the one before it (value); moves b past it. Inlined into both readers,
  // so decode_into keeps b and value in registers.
  [[gnu::always_inline]] static inline void decode_entry(const std::uint8_t*& b, std::uint32_t& value) {
    const std::uint8_t first = b[0];
    if (first < two_bytes) [[likely]] {
      value += unzigzag(first);
      b += 1;
    } else if (first < absolute) {
      value += unzigzag(static_cast<std::uint32_t>(first & 0x3FU) << 8 | b[1]);
      b += 2;
    } else {
      value = static_cast<std::uint32_t>(b[1]) | static_cast<std::uint32_t>(b[2]) << 8 |
              static_cast<std::uint32_t>(b[3]) << 16 | static_cast<std::uint32_t>(b[4]) << 24;
      b += 5;
    }
  }

  class iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = std::uint32_t;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = std::uint32_t;
    iterator() = default;
    iterator(const std::uint8_t* b, std::uint32_t i, std::uint32_t left) : b_(b), value_(i), left_(left) {
      if (left_ > 0) decode();
    }
    std::uint32_t operator*() const { return value_; }
    iterator& operator++() {
      if (--left_ > 0) decode();
      return *this;
    }
    iterator operator++(int) {
      iterator old = *this;
      ++*this;
      return old;
    }
    // Iterators of one list compare by how many entries remain.
    bool operator==(const iterator& o) const { return left_ == o.left_; }

   private:
    void decode() { decode_entry(b_, value_); }
    const std::uint8_t* b_ = nullptr;
    std::uint32_t value_ = 0, left_ = 0;
  };

  PackedList(const std::uint8_t* bytes, std::uint32_t i, std::uint32_t count) : bytes_(bytes), i_(i), count_(count) {}
  // Every entry into out[0 .. size()), in order: the loops' bulk read, with the decoder's state in
  // registers (an iterator kept in memory and a call per entry cost more than the entries' use).
  // (The count is read once: out may alias it as far as the compiler knows, which made it reload
  // count_ after every store, a fifth of the loop's time.)
  void decode_into(std::uint32_t* out) const {
    const std::uint8_t* b = bytes_;
    std::uint32_t value = i_;
    const std::uint32_t count = count_;
    for (std::uint32_t k = 0; k < count; ++k) {
      decode_entry(b, value);
      out[k] = value;
    }
  }
  iterator begin() const { return {bytes_, i_, count_}; }
  iterator end() const { return {bytes_, i_, 0}; }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }

 private:
  const std::uint8_t* bytes_;
  std::uint32_t i_, count_;
};

class PackedLists {
 public:
  // Drops every list and makes room for the lists of `particles` particles, written by threads
  // 0 .. threads - 1 (put may then run in all of them at once).
  void reset(std::size_t particles, int threads);
  // In thread `thread`: i's list is j[0 .. n) (replacing an earlier list of i).
  void put(int thread, std::uint32_t i, const std::uint32_t* j, std::size_t n);

  PackedList of(std::uint32_t i) const {
    const Span s = spans_[i];
    return {s.count == 0 ? nullptr : blocks_[s.block].bytes.get() + s.offset, i, s.count};
  }
  // Bytes held (blocks and spans), for memory accounting.
  std::size_t bytes() const;

 private:
  static constexpr std::size_t block_bytes = std::size_t{1} << 17;
  struct Block {
    std::unique_ptr<std::uint8_t[]> bytes;
    std::size_t size = 0;
  };
  struct Span {
    std::uint32_t block = 0, offset = 0, count = 0;  // offset in bytes; count in entries
  };
  struct alignas(64) Cursor {  // a thread's place in its block (one cache line per thread)
    std::uint8_t* bytes = nullptr;
    std::uint32_t block = 0;
    std::size_t used = 0, size = 0;
  };
  // A block of at least `bytes` bytes for this build, as a fresh cursor. Thread-safe.
  Cursor take_block(std::size_t bytes);

  std::vector<Block> blocks_;  // [0, in_use_) hold this build's lists; the rest are spare
  std::size_t in_use_ = 0;
  std::vector<Cursor> cursors_;  // per thread
  std::vector<Span> spans_;      // per particle
};

}  // namespace arena
