// libFuzzer target: the `dem run` config reader on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "quicksand/config/run_config.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  qs::fuzz::single_thread();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  qs::fuzz::expect_load_or_error([&] { (void)qs::read_run_config_text(text, "fuzz.json"); });
  return 0;
}
