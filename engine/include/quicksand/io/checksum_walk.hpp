// A file's checksum computed in a child process, so that a file on which
// HDF5 loops or crashes cannot hang or crash the reader (files/checkpoint.hpp
// walks every checkpoint so before reading it).
#pragma once
#include <string>

namespace qs {

// HDF5 1.10 can loop for ever or crash on some damaged files (a corrupt
// global heap under a string attribute, a corrupt attribute table), where
// no check of ours can run first. So a
// checkpoint is first walked whole (its checksum computed) in a child
// process; one whose walk does not end within `seconds`, or kills the
// child, is refused as unusable, so that a retry starts over instead of
// hanging or crashing again.
struct ChecksumWalk {
  enum class Outcome {
    verified,  // walked, the checksum matches
    absent,    // walked, the file has no checksum
    mismatch,  // walked, the checksum differs (message)
    failed,    // the walk stopped with an error (message)
    hung,      // no answer within the time limit (the child is killed)
    crashed,   // the child died without an answer (HDF5 crashed on the file)
  };
  Outcome outcome;
  std::string message;
};
// `in_child`, when given, runs first in the child (a fuzzer silences its
// crash reports there).
ChecksumWalk walk_in_child(const std::string& path, double seconds, void (*in_child)() = nullptr);

// The time a sound checkpoint of this size may take to walk, with a wide
// margin (30 s, and 1 s per 20 MB).
double walk_time_limit(const std::string& path);

}  // namespace qs
