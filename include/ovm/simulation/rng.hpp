// Counter-based random streams (Random123 Philox4x32-10): the numbers of a path are a pure
// function of (seed, path index, purpose, position), so every path, and every estimate built
// from paths, is the same for any number of threads and any order of work.
#pragma once

#include <Random123/philox.h>

#include <array>
#include <cstdint>

#include "ovm/arithmetic/simd_dispatch.hpp"

namespace ovm {

// What a stream is for; part of the counter, so the streams never overlap.
enum class StreamTag : std::uint32_t { normal = 0, bridge = 1, normal_tail = 2 };

class PhiloxStream {
 public:
  using Engine = r123::Philox4x32;

  PhiloxStream(std::uint64_t seed, std::uint64_t path)
      : key_{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}},
        path_(path) {}

  // The 128 random bits of block `block` (block < 2^60) of the stream `tag`.
  std::array<std::uint32_t, 4> block(StreamTag tag, std::uint64_t block) const {
    const Engine::ctr_type ctr = {{static_cast<std::uint32_t>(block),
                                   static_cast<std::uint32_t>((block >> 32) & 0x0fffffffu) |
                                       (static_cast<std::uint32_t>(tag) << 28),
                                   static_cast<std::uint32_t>(path_),
                                   static_cast<std::uint32_t>(path_ >> 32)}};
    const Engine::ctr_type r = Engine()(ctr, key_);
    return {r[0], r[1], r[2], r[3]};
  }

  // The paths of blocks_across: this stream's and the kAcross - 1 after it (the same seed).
  static constexpr int kAcross = 16;
  // Blocks first .. first + count - 1 of those paths' streams `tag`, the same as block(), as
  // 64-bit words: block first + i of path path + l gives out[2i][l] = w1 w0 and
  // out[2i + 1][l] = w3 w2 (high word first); with SSE2, AVX2 or AVX-512 (isa:
  // simd_dispatch.hpp; automatic: the widest the CPU has; generic: SSE2), the same words
  // whichever.
  void blocks_across(StreamTag tag, std::uint64_t first, int count, std::uint64_t (*out)[kAcross],
                     simd::Isa isa = simd::Isa::automatic) const;

  // Two uniforms in the open interval (0, 1), 52 random bits each, from one block.
  std::array<double, 2> uniforms(StreamTag tag, std::uint64_t block_index) const {
    const std::array<std::uint32_t, 4> w = block(tag, block_index);
    return {to_open_unit(w[0], w[1]), to_open_unit(w[2], w[3])};
  }

  // The 64-bit word with high half hi and low half lo.
  static std::uint64_t join(std::uint32_t lo, std::uint32_t hi) {
    return (static_cast<std::uint64_t>(hi) << 32) | lo;
  }
  // (k + 1/2) 2^-52 for the top 52 bits k of w: exact, never 0, never 1.
  static double to_open_unit(std::uint64_t w) {
    return (static_cast<double>(w >> 12) + 0.5) * 0x1p-52;
  }
  static double to_open_unit(std::uint32_t lo, std::uint32_t hi) {
    return to_open_unit(join(lo, hi));
  }

 private:
  Engine::key_type key_;
  std::uint64_t path_;
};

}  // namespace ovm
