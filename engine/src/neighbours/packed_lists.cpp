#include "neighbours/packed_lists.hpp"

#include <algorithm>
#include <utility>

namespace arena {

namespace {

// j - prev as an unsigned number whose low bit is the sign (0, -1, 1, -2, ... -> 0, 1, 2, 3, ...),
// or 2^32 and above when it needs the four-byte form.
std::uint64_t zigzag(std::uint32_t prev, std::uint32_t j) {
  const std::int64_t d = static_cast<std::int64_t>(j) - static_cast<std::int64_t>(prev);
  return d >= 0 ? static_cast<std::uint64_t>(d) << 1 : (static_cast<std::uint64_t>(-d) << 1) - 1;
}

std::size_t encoded_bytes(std::uint64_t z) { return z < 0x80 ? 1 : z < 0x4000 ? 2 : 5; }

}  // namespace

void PackedLists::reset(std::size_t particles, int threads) {
  blocks_.resize(in_use_);  // the spares the last build left unused
  in_use_ = 0;
  cursors_.assign(static_cast<std::size_t>(std::max(threads, 1)), Cursor{});
  spans_.assign(particles, Span{});
}

PackedLists::Cursor PackedLists::take_block(std::size_t bytes) {
  Cursor cursor;
#pragma omp critical(arena_packed_lists)
  {
    auto spare = std::find_if(blocks_.begin() + static_cast<std::ptrdiff_t>(in_use_), blocks_.end(),
                              [&](const Block& b) { return b.size >= bytes; });
    if (spare == blocks_.end()) {
      const std::size_t size = std::max(block_bytes, bytes);
      blocks_.push_back({std::make_unique_for_overwrite<std::uint8_t[]>(size), size});
      spare = blocks_.end() - 1;
    }
    std::iter_swap(spare, blocks_.begin() + static_cast<std::ptrdiff_t>(in_use_));
    const Block& block = blocks_[in_use_];
    cursor = {block.bytes.get(), static_cast<std::uint32_t>(in_use_), 0, block.size};
    ++in_use_;
  }
  return cursor;
}

void PackedLists::put(int thread, std::uint32_t i, const std::uint32_t* j, std::size_t n) {
  std::size_t bytes = 0;
  for (std::size_t k = 0; k < n; ++k) bytes += encoded_bytes(zigzag(k == 0 ? i : j[k - 1], j[k]));
  Cursor& c = cursors_[static_cast<std::size_t>(thread)];
  if (c.used + bytes > c.size) c = take_block(bytes);
  spans_[i] = {c.block, static_cast<std::uint32_t>(c.used), static_cast<std::uint32_t>(n)};
  std::uint8_t* out = c.bytes + c.used;
  std::uint32_t prev = i;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t z = zigzag(prev, j[k]);
    if (z < 0x80) {
      *out++ = static_cast<std::uint8_t>(z);
    } else if (z < 0x4000) {
      *out++ = static_cast<std::uint8_t>(PackedList::two_bytes | z >> 8);
      *out++ = static_cast<std::uint8_t>(z & 0xFFU);
    } else {
      *out++ = PackedList::absolute;
      for (int shift = 0; shift < 32; shift += 8) *out++ = static_cast<std::uint8_t>(j[k] >> shift);
    }
    prev = j[k];
  }
  c.used += bytes;
}

std::size_t PackedLists::bytes() const {
  std::size_t bytes = 0;
  for (const auto& b : blocks_) bytes += b.size;
  return bytes + spans_.capacity() * sizeof(Span);
}

}  // namespace arena
