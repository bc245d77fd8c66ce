// HistoryBlock's eight-record transposes (AVX-512 builds) against its
// field-by-field load and store: every field of eight records with distinct
// values, at an offset inside the block, both ways.
#include <gtest/gtest.h>

#include <cstring>

#include "quicksand/contact/history_block.hpp"

namespace qs::test {
namespace {

ContactState record_with(int seed) {
  ContactState c;
  const double b = 1.0 + seed;
  c.tangential_force = Vec3(b * 0.1, -b * 0.2, b * 0.3);
  c.axis = Vec3(b * 1.1, b * 1.2, -b * 1.3);
  c.t_star = b * 2.5;
  c.t_2star = -b * 3.5;
  c.normal_force_prev = b * 4.5;
  c.mode = static_cast<std::int8_t>(seed % 3);
  c.sliding = static_cast<std::int8_t>(seed % 2);
  return c;
}

bool same(const ContactState& a, const ContactState& b) {
  return std::memcmp(a.tangential_force.data(), b.tangential_force.data(), sizeof(Vec3)) == 0 &&
         std::memcmp(a.axis.data(), b.axis.data(), sizeof(Vec3)) == 0 && a.t_star == b.t_star &&
         a.t_2star == b.t_2star && a.normal_force_prev == b.normal_force_prev && a.mode == b.mode &&
         a.sliding == b.sliding;
}

#if defined(QUICKSAND_SIMD_INTRINSICS)
TEST(HistoryBlock, EightRecordsLoadAndStoreAsOneByOne) {
  ContactState in[8];
  const ContactState* in_ptr[8];
  for (int c = 0; c < 8; ++c) {
    in[c] = record_with(c);
    in_ptr[c] = &in[c];
  }
  const std::size_t q = 13;  // not a multiple of 8
  HistoryBlock eight{}, one{};
  eight.load_eight(q, in_ptr);
  for (int c = 0; c < 8; ++c) one.load<true>(q + c, in[c]);
  EXPECT_EQ(std::memcmp(&eight, &one, sizeof(HistoryBlock)), 0);

  ContactState out[8];
  ContactState* out_ptr[8];
  for (int c = 0; c < 8; ++c) out_ptr[c] = &out[c];
  one.store_eight(q, out_ptr);
  for (int c = 0; c < 8; ++c) EXPECT_TRUE(same(out[c], in[c])) << "record " << c;
}
#else
TEST(HistoryBlock, EightRecordsLoadAndStoreAsOneByOne) {
  GTEST_SKIP() << "built without AVX-512 intrinsics: the eight-record transposes are not compiled";
}
#endif

}  // namespace
}  // namespace qs::test
