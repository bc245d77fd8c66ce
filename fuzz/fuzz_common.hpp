// Shared by the fuzz targets: the readers' contract is that any input either
// loads or fails with a qs::Error (one line, naming the problem). Any other
// exception, like a crash, sanitizer report, hang or huge allocation, is a
// bug: it is reported and the process aborts so libFuzzer records the input.
#pragma once
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "quicksand/types.hpp"

namespace qs::fuzz {

template <class F>
void expect_load_or_error(F&& f) {
  try {
    f();
  } catch (const qs::Error& e) {
    const std::string msg = e.what();
    if (msg.empty()) {
      std::fprintf(stderr, "fuzz: qs::Error with an empty message\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: exception other than qs::Error escaped the reader: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: non-standard exception escaped the reader\n");
    std::abort();
  }
}

inline void single_thread() { omp_set_num_threads(1); }

// The file readers read a path: the input is written to it whole first.
inline void write_input(const std::string& path, const unsigned char* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    std::abort();
  }
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

}  // namespace qs::fuzz
