// The integer image shift k of a pair (j's image is s_j + k), packed into
// four bytes: one byte per component, biased by 128, x in the high byte.
// A list holds one per pair and one per candidate, and twelve bytes of
// Vec3i each were 15 % of a large sample's peak memory. Shifts are small
// (the list's search gives -1, 0 or 1; a sample file allows -2..2), and
// the biased bytes make the packed value order the lexicographic order of
// (k_x, k_y, k_z), the order the list's pairs are sorted in.
#pragma once
#include <cstdint>
#include <string>

#include "quicksand/types.hpp"

namespace qs {

class ImageShift {
 public:
  static constexpr int kMin = -128, kMax = 127;

  ImageShift() : code_(pack(0, 0, 0)) {}
  explicit ImageShift(const Vec3i& k) {
    for (int a = 0; a < 3; ++a)
      if (k[a] < kMin || k[a] > kMax)
        throw Error("neighbour list: image shift component " + std::to_string(k[a]) + " outside [-128, 127]");
    code_ = pack(k[0], k[1], k[2]);
  }

  // Component a of a packed shift: a loop over packed shifts vectorises.
  static int component(std::uint32_t code, int a) {
    return static_cast<int>((code >> (16 - 8 * a)) & 0xffu) - 128;
  }
  int operator[](int a) const { return component(code_, a); }
  Vec3i vector() const { return Vec3i((*this)[0], (*this)[1], (*this)[2]); }
  std::uint32_t code() const { return code_; }

  bool operator==(const ImageShift& o) const { return code_ == o.code_; }
  bool operator!=(const ImageShift& o) const { return code_ != o.code_; }
  bool operator<(const ImageShift& o) const { return code_ < o.code_; }

 private:
  static std::uint32_t pack(int x, int y, int z) {
    return (static_cast<std::uint32_t>(x + 128) << 16) | (static_cast<std::uint32_t>(y + 128) << 8) |
           static_cast<std::uint32_t>(z + 128);
  }
  std::uint32_t code_;
};
static_assert(sizeof(ImageShift) == 4, "one packed word per shift");

}  // namespace qs
