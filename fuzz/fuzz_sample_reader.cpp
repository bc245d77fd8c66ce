// libFuzzer target: qs::load_sample (HDF5 sample / run file reader) on
// arbitrary bytes, written to a file in /dev/shm (memory, no disk I/O).
// Besides the qs::Error contract, every HDF5 object the reader opened must be
// closed again afterwards (a leaked handle would keep the file open).
#include <hdf5.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/files/sample.hpp"

namespace {
std::string path;
}

// Leaks inside HDF5 1.10 itself on corrupt metadata: an object header that
// fails to decode while the metadata cache loads it leaks the decode buffer
// (valgrind: H5Lexists ... H5O_protect -> H5C_protect -> deserialize ->
// H5FL_blk_malloc). The reader cannot avoid them (the call is a plain
// H5Lexists on a valid handle); they are a few dozen bytes per corrupt file.
// Debian's libhdf5 has no frame pointers, so ASan's stacks end at the first
// HDF5 frame and only the module name can match. load_sample never takes
// ownership of HDF5-allocated memory (no variable-length strings), so nothing
// of ours hides behind this; our HDF5 handles are checked below
// (H5Fget_obj_count).
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

// A corrupt length field makes HDF5's metadata cache ask malloc for absurd
// sizes (fuzz/regressions/sample/hdf5_object_header_claims_134TB.h5: 134 TB
// in H5C_protect). In a normal build malloc returns NULL and HDF5 fails
// cleanly (the reader then reports a qs::Error); ASan by default aborts
// instead. Let ASan return NULL too, so the harness sees what users see.
// (An allocation that succeeds but exceeds -malloc_limit_mb still counts as
// a finding.)
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  qs::fuzz::single_thread();
  const char* dir = std::getenv("QS_FUZZ_TMPDIR");
  path = std::string(dir ? dir : "/dev/shm") + "/quicksand_fuzz_sample_" + std::to_string(getpid()) + ".h5";
  std::atexit([] { std::remove(path.c_str()); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  qs::fuzz::write_input(path, data, size);
  qs::fuzz::expect_load_or_error([&] {
    qs::Stepper stepper;
    (void)qs::load_sample(path, qs::EngineSettings{}, stepper);
  });
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open != 0) {
    std::fprintf(stderr, "fuzz: %zd HDF5 objects left open after load_sample\n", open);
    std::abort();
  }
  return 0;
}
