// Outputs are put on disk whole or not at all. A file is first assembled in
// memory (h5::MemoryFile), then written under a temporary sibling name with
// every system call's status checked, flushed to the device, and renamed over
// the final name. A full disk, a quota or an I/O error therefore leaves the
// final name as it was (absent, or the previous file unchanged), removes the
// temporary, and reports one line naming the file and the cause.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace qs {

// Throws Error ("output: cannot write PATH: No space left on device") on any
// failure, after removing the temporary.
void write_file_atomically(const std::string& final_path, const std::vector<unsigned char>& bytes);

// Before any work: the directory of an output must exist.
void check_output_directory(const std::string& final_path);

// Temporaries of final_path left by processes that no longer run (a
// SIGKILL cannot clean up after itself) are removed.
void remove_stale_temporaries(const std::string& final_path);

// An output must not be one of the command's inputs: the same path, a
// symbolic link to it or a hard link of it (the same device and inode).
// `what` names the input in the message ("the sample", "the config").
void require_not_an_input(const std::string& output, const std::string& input, const std::string& what);

}  // namespace qs
