// `dem bench`: cost per particle-step of constant-volume UTC on a sample.
#pragma once
#include <optional>
#include <string>

namespace qs {

struct BenchOptions {
  std::string sample_path;  // empty: build a quick dense 3600-sphere sample
  std::int64_t steps = 2000;
  std::optional<int> threads;
  int replicate = 1;  // tile the sample k x k x k
  std::string tangential;  // empty: the engine default (Mindlin-Deresiewicz)
  bool workload = false;   // also time the real job types (quicksand/workload_bench.hpp)
};

int bench_command(const BenchOptions& options);

}  // namespace qs
