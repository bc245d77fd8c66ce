// Outputs are put on disk whole or not at all. A file is first assembled in
// memory (h5::MemoryFile), then written under a temporary sibling name with
// every system call's status checked, flushed to the device, and renamed over
// the final name. A full disk, a quota or an I/O error therefore leaves the
// final name as it was (absent, or the previous file unchanged), removes the
// temporary, and reports one line naming the file and the cause.
//
// Only regular files are replaced: an output path that is a symbolic link, a
// FIFO, a device node, a socket or a directory is refused (a rename would
// destroy the link or the node and leave its target as it was). Inputs must
// be regular files too (a symbolic link to one is fine): reading a FIFO would
// block before any signal could stop the command.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace qs {

// Throws Error ("output: cannot write PATH: No space left on device") on any
// failure, after removing the temporary.
void write_file_atomically(const std::string& final_path, const std::vector<unsigned char>& bytes);

// The temporary write_file_atomically uses for final_path in this process.
std::string temporary_name(const std::string& final_path);

// Before any work: the directory of an output must exist.
void check_output_directory(const std::string& final_path);

// Before any work: an output path that exists must be a regular file (the
// message says what it is instead and what to do).
void require_replaceable_output(const std::string& final_path);

// Before opening it: an input must exist and be a regular file (after
// following symbolic links). `what` names it ("sample", "config").
void require_regular_input(const std::string& path, const std::string& what);

// Before the first step: the output's file system has `bytes` free for
// `what` ("its first checkpoint"); otherwise one line ending in "No space
// left on device". (A file system that reports no sizes passes.)
void require_room(const std::string& final_path, std::size_t bytes, const std::string& what);

// An output must not be one of the command's inputs: the same path, a
// symbolic link to it or a hard link of it (the same device and inode).
// `what` names the input in the message ("the sample", "the config").
void require_not_an_input(const std::string& output, const std::string& input, const std::string& what);

}  // namespace qs
