// libFuzzer target: qs::read_checkpoint (the checkpoint reader of `dem run
// --resume`) on arbitrary bytes, written to a file in /dev/shm. Each input is
// walked in a child first, as `dem run` does, then read twice: as `--resume` reads it (its checksum verified first, so most
// mutations stop there) and with the checksum check off, to reach the reader
// behind it (a file edited on purpose can carry a correct checksum). Besides
// the qs::Error contract, every HDF5 object opened must be closed again.
// The seeds (fuzz/corpus/checkpoint) are checkpoints of kConfig.
#include <fcntl.h>
#include <hdf5.h>
#include <sanitizer/common_interface_defs.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "quicksand/files/checkpoint.hpp"
#include "quicksand/config/run_config.hpp"

namespace {

// The config of the seed checkpoints, byte for byte (a checkpoint of
// another config is refused before its contents are read).
const char* kConfig =
    R"({"control": {"type": "strain_rate", "rates": [1e-9, -5e-10, -5e-10]}, "stop": {"steps": 1000000}, )"
    R"("output": {"every_steps": 1000}, "snapshots": {"at_eps_dev": [0.0]}, "measure": ["fabric"]})";

std::string path;
const qs::RunConfig* config = nullptr;

// In the walk's child: a crash there (inside HDF5) is the walk's outcome,
// not a finding of this process, so it writes no artifact and no report
// (a report in the log would mislead fuzz/classify_finding.sh).
void no_death_callback() {}
void quiet_child() {
  __sanitizer_set_death_callback(no_death_callback);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) ::dup2(null, STDERR_FILENO);
}

}  // namespace

// As in fuzz_sample_reader.cpp: leaks inside libhdf5 on corrupt metadata,
// and malloc failures reported as NULL (what users' builds see).
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  qs::fuzz::single_thread();
  const char* dir = std::getenv("QS_FUZZ_TMPDIR");
  path = std::string(dir ? dir : "/dev/shm") + "/quicksand_fuzz_checkpoint_" + std::to_string(getpid()) + ".h5";
  std::atexit([] { std::remove(path.c_str()); });
  static const qs::RunConfig cfg = qs::read_run_config_text(kConfig, "fuzz.json");
  config = &cfg;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  qs::fuzz::write_input(path, data, size);
  // HDF5 1.10 loops for ever or crashes on some damaged files (a corrupt
  // global heap under a string attribute, a corrupt attribute table) before
  // any check of ours can run: what dem run does against it (the walk in a
  // child, with a time limit) is done here too, and the input is read in
  // this process only when the walk ended (a hang or a crash in the child
  // is reported as skipped: the run refuses such a file).
  const qs::ChecksumWalk walk = qs::walk_in_child(path, 1.0, quiet_child);
  if (walk.outcome == qs::ChecksumWalk::Outcome::hung || walk.outcome == qs::ChecksumWalk::Outcome::crashed) {
    std::fprintf(stderr, "checkpoint reader: skipped an input whose checksum walk %s (inside HDF5)\n",
                 walk.outcome == qs::ChecksumWalk::Outcome::hung ? "did not end within 1 s" : "crashed");
    return 0;
  }
  const bool walked = walk.outcome != qs::ChecksumWalk::Outcome::failed;
  for (bool verify : {true, false}) {
    if (!verify && !walked) break;  // (the reader would reach objects the walk did not)
    qs::CheckpointReadOptions options;
    options.verify_checksum = verify;
    qs::fuzz::expect_load_or_error([&] {
      qs::Stepper stepper;
      (void)qs::read_checkpoint(path, *config, std::nullopt, stepper, options);
    });
    const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
    if (open != 0) {
      std::fprintf(stderr, "fuzz: %zd HDF5 objects left open after read_checkpoint\n", open);
      std::abort();
    }
  }
  return 0;
}
