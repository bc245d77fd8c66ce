cmake_minimum_required(VERSION 3.20)
project(quicksand VERSION 0.1.0 LANGUAGES CXX C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(QUICKSAND_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUICKSAND_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
option(QUICKSAND_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments everything with ASan+UBSan)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_compile_options(-Wall -Wextra -Wpedantic)
# Bit-reproducibility: no fused multiply-add contraction, no fast-math.
add_compile_options(-ffp-contract=off)
# sqrt without the errno call, and arithmetic that may be computed on lanes
# whose result a select then drops (the contact laws' branches as SIMD
# selects): vectorisable; the results are the same.
add_compile_options(-fno-math-errno -fno-trapping-math)
if(QUICKSAND_NATIVE)
  add_compile_options(-march=native)
endif()
# The pair kernel's stages are SIMD loops. AVX2 runs them 4 doubles
# wide (SSE2, the x86-64 baseline: 2); without FMA (Eigen would use it on its
# own, whatever -ffp-contract says) every result is the same bits as the
# baseline build's. Used when the building machine can run it.
option(QUICKSAND_AVX2 "Use AVX2 (without FMA) when the build machine supports it" ON)
if(QUICKSAND_AVX2 AND NOT QUICKSAND_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-mavx2 -mno-fma")
  check_cxx_source_runs("
    #include <immintrin.h>
    int main() {
      if (!__builtin_cpu_supports(\"avx2\")) return 1;
      volatile double x = 2.0;
      __m256d v = _mm256_sqrt_pd(_mm256_set1_pd(x));
      return _mm256_cvtsd_f64(v) > 1.0 ? 0 : 1;
    }" QUICKSAND_HAVE_AVX2)
  unset(CMAKE_REQUIRED_FLAGS)
  if(QUICKSAND_HAVE_AVX2)
    add_compile_options(-mavx2 -mno-fma)
  endif()
endif()
# On top of AVX2, the SIMD kernels alone may use AVX-512 (8 doubles wide;
# quicksand/simd_target.hpp says why only they): the same bits again.
option(QUICKSAND_AVX512 "Run the SIMD kernels with AVX-512 when the build machine supports it" ON)
if(QUICKSAND_AVX512 AND QUICKSAND_HAVE_AVX2)
  set(CMAKE_REQUIRED_FLAGS "-mavx512f -mavx512vl -mavx512dq -mavx512bw -mavx512cd -mno-fma")
  check_cxx_source_runs("
    #include <immintrin.h>
    int main() {
      if (!__builtin_cpu_supports(\"avx512f\") || !__builtin_cpu_supports(\"avx512vl\") ||
          !__builtin_cpu_supports(\"avx512dq\") || !__builtin_cpu_supports(\"avx512bw\") ||
          !__builtin_cpu_supports(\"avx512cd\"))
        return 1;
      volatile double x = 2.0;
      __m512d v = _mm512_sqrt_pd(_mm512_set1_pd(x));
      return _mm512_cvtsd_f64(v) > 1.0 ? 0 : 1;
    }" QUICKSAND_HAVE_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
  if(QUICKSAND_HAVE_AVX512)
    add_compile_definitions(QUICKSAND_SIMD_AVX512)
  endif()
endif()

if(QUICKSAND_FUZZ)
  # Everything (engine library, dem) is built with the sanitizers and with
  # coverage for libFuzzer; the fuzz targets add the libFuzzer driver.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(engine)
if(QUICKSAND_FUZZ)
  add_subdirectory(fuzz)
endif()

if(QUICKSAND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
