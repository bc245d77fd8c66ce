// The packed image shift: exact components over its whole range, the
// packed order equal to the lexicographic order the list is sorted in, and
// a component it cannot hold refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "quicksand/image_shift.hpp"

namespace qs {
namespace {

TEST(ImageShift, HoldsEveryComponentOfItsRangeExactly) {
  for (int v = ImageShift::kMin; v <= ImageShift::kMax; ++v)
    for (int a = 0; a < 3; ++a) {
      Vec3i k(3 - a, -a, a);  // the other components differ, to catch a byte read from the wrong place
      k[a] = v;
      const ImageShift s(k);
      ASSERT_EQ(s.vector(), k) << "component " << a << " = " << v;
      ASSERT_EQ(ImageShift::component(s.code(), a), v);
    }
  EXPECT_EQ(ImageShift().vector(), Vec3i::Zero());
}

TEST(ImageShift, OrdersAsItsComponentsDoLexicographically) {
  std::vector<Vec3i> ks;
  for (int x : {-128, -2, -1, 0, 1, 2, 127})
    for (int y : {-128, -1, 0, 1, 127})
      for (int z : {-128, -2, 0, 2, 127}) ks.emplace_back(x, y, z);
  for (const Vec3i& p : ks)
    for (const Vec3i& q : ks) {
      const bool lexicographic = std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
      ASSERT_EQ(ImageShift(p) < ImageShift(q), lexicographic) << p.transpose() << " vs " << q.transpose();
      ASSERT_EQ(ImageShift(p) == ImageShift(q), p == q);
    }
}

TEST(ImageShift, RefusesAComponentItCannotHold) {
  EXPECT_THROW(ImageShift(Vec3i(128, 0, 0)), Error);
  EXPECT_THROW(ImageShift(Vec3i(0, -129, 0)), Error);
  EXPECT_THROW(ImageShift(Vec3i(0, 0, 1 << 20)), Error);
}

}  // namespace
}  // namespace qs
