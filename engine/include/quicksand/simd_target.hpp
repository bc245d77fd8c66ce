// The SIMD kernels (the contact pipeline's stages, the tangential laws) may
// use AVX-512 while everything else, Eigen included, is built for AVX2:
// Eigen enables FMA whenever it sees AVX-512, and FMA would change the bits.
// AVX-512 itself only runs the same IEEE operations on more lanes, so the
// results are the same bits as the baseline build's. QUICKSAND_SIMD_AVX512
// is defined by the build when the building machine runs AVX-512.
#pragma once

#if defined(QUICKSAND_SIMD_AVX512)
#define QUICKSAND_SIMD_BEGIN \
  _Pragma("GCC push_options") \
      _Pragma("GCC target(\"avx512f,avx512vl,avx512dq,avx512bw,avx512cd,prefer-vector-width=512\")")
#define QUICKSAND_SIMD_END _Pragma("GCC pop_options")
#else
#define QUICKSAND_SIMD_BEGIN
#define QUICKSAND_SIMD_END
#endif

// Hand-written AVX-512 (intrinsics: the register transposes and compresses
// that move data between records and SIMD blocks) needs that target region,
// which only GCC's pragmas give (clang, which builds the fuzz targets,
// ignores them). Without it the same loops run as scalar code: only data
// moves in them, so the bits are the same.
#if defined(QUICKSAND_SIMD_AVX512) && defined(__GNUC__) && !defined(__clang__)
#define QUICKSAND_SIMD_INTRINSICS 1
#endif

namespace qs {

// What the SIMD kernels are compiled for (`dem --version`): AVX-512 in the
// target regions above or by the compiler's own flags (a native build), else
// AVX2 by the build's flags, else the x86-64 (or other) baseline.
constexpr const char* simd_level() {
#if defined(QUICKSAND_SIMD_INTRINSICS) || defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__)
  return "avx2";
#else
  return "baseline";
#endif
}

}  // namespace qs
