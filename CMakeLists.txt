cmake_minimum_required(VERSION 3.20)
# One version for the engine and the analysis package: the VERSION file
# (analysis/quicksand_analysis reads it too). CMake reconfigures when it changes.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/VERSION" quicksand_version)
string(STRIP "${quicksand_version}" quicksand_version)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/VERSION")
project(quicksand VERSION ${quicksand_version} LANGUAGES CXX C)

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
# Loops start on 32-byte boundaries: the contact pipeline's speed otherwise
# moved by ~4 % with unrelated code changes that only shifted where its loops
# landed (an A/B of the same source with and without dead code: 100.2 vs
# 97.1 ns per particle-step; with this flag 97.3).
add_compile_options(-falign-loops=32)
if(QUICKSAND_NATIVE)
  add_compile_options(-march=native)
  # (Eigen may fuse multiply-adds then: tests allow the last bits to differ.)
  add_compile_definitions(QUICKSAND_NATIVE_BUILD)
endif()
# var: a program built with `flags` runs here, on a CPU with every feature
# named after them (as __builtin_cpu_supports spells them).
include(CheckCXXSourceRuns)
function(quicksand_check_cpu var flags)
  set(checks "")
  foreach(feature IN LISTS ARGN)
    string(APPEND checks "if (!__builtin_cpu_supports(\"${feature}\")) return 1;\n")
  endforeach()
  set(CMAKE_REQUIRED_FLAGS "${flags}")
  check_cxx_source_runs("int main() {\n__builtin_cpu_init();\n${checks}return 0;\n}" ${var})
endfunction()
# The pair kernel's stages are SIMD loops. AVX2 runs them 4 doubles
# wide (SSE2, the x86-64 baseline: 2); without FMA (Eigen would use it on its
# own, whatever -ffp-contract says) every result is the same bits as the
# baseline build's. Used when the building machine can run it.
option(QUICKSAND_AVX2 "Use AVX2 (without FMA) when the build machine supports it" ON)
set(quicksand_simd_x86 FALSE)
if(NOT QUICKSAND_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(quicksand_simd_x86 TRUE)
endif()
if(QUICKSAND_AVX2 AND quicksand_simd_x86)
  quicksand_check_cpu(QUICKSAND_HAVE_AVX2 "-mavx2 -mno-fma" avx2)
  if(QUICKSAND_HAVE_AVX2)
    add_compile_options(-mavx2 -mno-fma)
  endif()
endif()
# On top of AVX2, the SIMD kernels alone may use AVX-512 (8 doubles wide;
# quicksand/simd_target.hpp says why only they): the same bits again.
option(QUICKSAND_AVX512 "Run the SIMD kernels with AVX-512 when the build machine supports it" ON)
if(QUICKSAND_AVX512 AND QUICKSAND_AVX2 AND quicksand_simd_x86 AND QUICKSAND_HAVE_AVX2)
  quicksand_check_cpu(QUICKSAND_HAVE_AVX512 "-mavx512f -mavx512vl -mavx512dq -mavx512bw -mavx512cd -mno-fma"
                      avx512f avx512vl avx512dq avx512bw avx512cd)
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
