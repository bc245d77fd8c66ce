// A thin, checked layer over the HDF5 C API: RAII handles and typed
// read/write of the few shapes the engine uses. Every failure throws
// qs::Error naming the file object, so a corrupt file gives one clear line.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/types.hpp"

namespace qs::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();
  hid_t id() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// A new file held in memory (HDF5's core driver without a backing store):
// writing into it never touches the disk, so it cannot fail for want of
// space; bytes() is the finished file, for write_file_atomically
// (io/atomic_file.hpp), which checks every system call.
class MemoryFile {
 public:
  MemoryFile();
  hid_t id() const { return file_.id(); }
  operator hid_t() const { return file_.id(); }
  std::vector<unsigned char> bytes() const;  // flushed, complete

 private:
  Handle file_;
};

Handle create_file(const std::string& path);  // truncates (tests that craft files)
Handle open_file(const std::string& path);    // read-only
Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& path);

// How a dataset is stored: contiguous, or in chunks compressed with
// deflate (after byte shuffling) for the large arrays written once and read
// whole (snapshots). Readers, the engine's and h5py, read both alike.
enum class Storage { contiguous, deflated };

// Row-major arrays with explicit dims. Every dataset the engine writes names
// its units in a string attribute `units` (SI: "m", "Pa", "N m", "1/s"; "1"
// for a dimensionless quantity, a count, an index or a flag), given at the
// write call; docs/file_formats.md lists them.
void write_doubles(hid_t parent, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims, const std::string& units,
                   Storage storage = Storage::contiguous);
void write_int64s(hid_t parent, const std::string& name, const std::int64_t* data,
                  const std::vector<hsize_t>& dims, const std::string& units,
                  Storage storage = Storage::contiguous);
void write_int8s(hid_t parent, const std::string& name, const std::int8_t* data,
                 const std::vector<hsize_t>& dims, const std::string& units,
                 Storage storage = Storage::contiguous);
// Without units: for tests that craft input files only.
void write_doubles(hid_t parent, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims);
void write_int64s(hid_t parent, const std::string& name, const std::int64_t* data,
                  const std::vector<hsize_t>& dims);
void write_int8s(hid_t parent, const std::string& name, const std::int8_t* data,
                 const std::vector<hsize_t>& dims);
std::vector<hsize_t> dims_of(hid_t parent, const std::string& name);
// Length of a one-dimensional dataset (any other rank is an error).
hsize_t length_of(hid_t parent, const std::string& name);
// Readers check the shape, the type (IEEE floats for doubles, standard
// integers for integers: no silent int -> double or string conversions), the
// layout (no external, virtual or oddly filtered storage) and that the file
// stores every claimed value, all before allocating; doubles must be finite.
std::vector<double> read_doubles(hid_t parent, const std::string& name,
                                 const std::vector<hsize_t>& expected_dims);
std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name,
                                      const std::vector<hsize_t>& expected_dims);
std::vector<std::int8_t> read_int8s(hid_t parent, const std::string& name,
                                    const std::vector<hsize_t>& expected_dims);

void write_attr(hid_t obj, const std::string& name, double value);
void write_attr(hid_t obj, const std::string& name, std::int64_t value);
void write_attr(hid_t obj, const std::string& name, const std::string& value);
bool has_attr(hid_t obj, const std::string& name);
// Attributes hold exactly one value of an accepted type (an integer attribute
// reads as a double; a double attribute is not read as an integer).
double read_attr_double(hid_t obj, const std::string& name);
std::int64_t read_attr_int(hid_t obj, const std::string& name);
std::string read_attr_string(hid_t obj, const std::string& name);

// Convenience for Vec3 / Mat3 arrays (N x 3, 3 x 3), with units as above.
void write_vec3s(hid_t parent, const std::string& name, const std::vector<Vec3>& v, const std::string& units,
                 Storage storage = Storage::contiguous);
void write_mat3(hid_t parent, const std::string& name, const Mat3& m, const std::string& units);
void write_vec3s(hid_t parent, const std::string& name, const std::vector<Vec3>& v);  // (tests)
void write_mat3(hid_t parent, const std::string& name, const Mat3& m);                // (tests)
std::vector<Vec3> read_vec3s(hid_t parent, const std::string& name, std::size_t n);
Mat3 read_mat3(hid_t parent, const std::string& name);

}  // namespace qs::h5
