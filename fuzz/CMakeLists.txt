# libFuzzer targets for the readers (configs, HDF5 samples, checkpoints). Built only
# with -DQUICKSAND_FUZZ=ON and clang; tools/fuzz.sh builds and runs them.
# The engine library itself is instrumented from the top-level CMakeLists
# (address, undefined, fuzzer-no-link) so coverage and sanitizers reach it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QUICKSAND_FUZZ needs clang (CC=clang CXX=clang++)")
endif()
foreach(target fuzz_run_config fuzz_prepare_config fuzz_sample_reader fuzz_checkpoint_reader)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE quicksand)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
