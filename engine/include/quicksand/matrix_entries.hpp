// A 3x3 matrix's entries as scalars, applied to a vector in Eigen's order,
// for SIMD loops that must give the bits of the Eigen expressions they
// replace. Eigen's order is not the same for every row: rows 0 and 1 (one
// SSE packet) as (M_r0 x0 + M_r1 x1) + M_r2 x2, row 2 as M_20 x0 + (M_21 x1
// + M_22 x2). The bits depend on it wherever M has off-diagonal entries
// (the preparation servo's h and L; a sample's h keeps small ones). A
// scaled product c (M x) Eigen evaluates as (c M) x: apply the entries of
// c M.
#pragma once

#include "quicksand/types.hpp"

namespace qs {

struct MatrixEntries {
  double m00, m01, m02, m10, m11, m12, m20, m21, m22;
  explicit MatrixEntries(const Mat3& a)
      : m00(a(0, 0)), m01(a(0, 1)), m02(a(0, 2)), m10(a(1, 0)), m11(a(1, 1)), m12(a(1, 2)),
        m20(a(2, 0)), m21(a(2, 1)), m22(a(2, 2)) {}
  void apply(double x0, double x1, double x2, double& y0, double& y1, double& y2) const {
    y0 = (m00 * x0 + m01 * x1) + m02 * x2;
    y1 = (m10 * x0 + m11 * x1) + m12 * x2;
    y2 = m20 * x0 + (m21 * x1 + m22 * x2);
  }
};

}  // namespace qs
