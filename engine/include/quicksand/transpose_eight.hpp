// An 8 x 8 block of doubles in eight AVX-512 registers, transposed in
// registers: how eight records of eight consecutive doubles become eight
// arrays of a SIMD block and back (quicksand/contact/history_block.hpp).
// Only data moves: no arithmetic, so no bits change.
#pragma once
#include "quicksand/simd_target.hpp"

#if defined(QUICKSAND_SIMD_INTRINSICS)
#include <immintrin.h>

namespace qs {

QUICKSAND_SIMD_BEGIN
// Rows r[0..7] become columns: r[f][c] <- r[c][f].
inline void transpose_eight(__m512d (&r)[8]) {
  // (Two-source permutes throughout: GCC 12's unpacklo/hi warn falsely of
  // an uninitialised operand.)
  __m512d t[8], u[8];
  const __m512i lo_pairs = _mm512_setr_epi64(0, 8, 2, 10, 4, 12, 6, 14), hi_pairs = _mm512_setr_epi64(1, 9, 3, 11, 5, 13, 7, 15);
  for (int a = 0; a < 4; ++a) {
    t[2 * a] = _mm512_permutex2var_pd(r[2 * a], lo_pairs, r[2 * a + 1]);      // r0[0] r1[0] r0[2] r1[2] ...
    t[2 * a + 1] = _mm512_permutex2var_pd(r[2 * a], hi_pairs, r[2 * a + 1]);  // r0[1] r1[1] r0[3] r1[3] ...
  }
  const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  for (int half = 0; half < 2; ++half) {  // rows 0-3, then 4-7
    const int b = 4 * half;
    u[b] = _mm512_permutex2var_pd(t[b], even, t[b + 2]);          // fields 0 and 4
    u[b + 1] = _mm512_permutex2var_pd(t[b], odd, t[b + 2]);       // 2 and 6
    u[b + 2] = _mm512_permutex2var_pd(t[b + 1], even, t[b + 3]);  // 1 and 5
    u[b + 3] = _mm512_permutex2var_pd(t[b + 1], odd, t[b + 3]);   // 3 and 7
  }
  const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  r[0] = _mm512_permutex2var_pd(u[0], low, u[4]);
  r[4] = _mm512_permutex2var_pd(u[0], high, u[4]);
  r[2] = _mm512_permutex2var_pd(u[1], low, u[5]);
  r[6] = _mm512_permutex2var_pd(u[1], high, u[5]);
  r[1] = _mm512_permutex2var_pd(u[2], low, u[6]);
  r[5] = _mm512_permutex2var_pd(u[2], high, u[6]);
  r[3] = _mm512_permutex2var_pd(u[3], low, u[7]);
  r[7] = _mm512_permutex2var_pd(u[3], high, u[7]);
}
QUICKSAND_SIMD_END

}  // namespace qs
#endif
