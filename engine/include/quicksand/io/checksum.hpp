// The checksum every file the engine writes carries (root attribute
// `checksum`, "sha256:" and 64 hex digits): SHA-256 of a canonical stream of
// every group, dataset and attribute in the file, so an edited value, a
// removed row or a flipped byte is found when the file is read back. The
// stream is defined in docs/file_formats.md ("Checksum"); it does not depend
// on how HDF5 laid the file out, only on names, types, shapes and values.
// It detects damage and careless edits, not forgery: whoever edits a file on
// purpose can recompute it, so the readers stay as strict as without it.
#pragma once
#include <hdf5.h>

#include <string>
#include <vector>

#include "quicksand/io/hdf5.hpp"

namespace qs {

inline constexpr const char* kChecksumAttribute = "checksum";

// "sha256:<hex>" of the open file (the root attribute `checksum` left out).
// Throws Error on objects it cannot cover (links, compound types, storage
// larger than the file) naming the object.
std::string file_checksum(hid_t file);

// The finished in-memory file with its checksum attribute written: what
// write_file_atomically (io/atomic_file.hpp) puts on disk.
std::vector<unsigned char> sealed_bytes(const h5::MemoryFile& file);

enum class ChecksumStatus { absent, verified };
// `absent` for a file written before checksums existed (or by hand); a
// mismatch throws Error("checksum mismatch: ...") naming what was expected.
ChecksumStatus verify_checksum(hid_t file);

}  // namespace qs
