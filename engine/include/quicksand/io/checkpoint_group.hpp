// The group of a checkpoint where a loading keeps its own state (under
// /resume/control): named values and small arrays, so that a loading saves
// and restores itself without naming the file format's types.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/types.hpp"

namespace qs {

class CheckpointGroup {
 public:
  // An open HDF5 group (its hid_t), held open by the caller meanwhile.
  explicit CheckpointGroup(std::int64_t hdf5_group) : group_(hdf5_group) {}

  void write(const std::string& name, double value);
  void write(const std::string& name, std::int64_t value);
  // Arrays name their units (docs/file_formats.md).
  void write(const std::string& name, const Mat3& m, const std::string& units);
  void write(const std::string& name, const double* values, std::size_t n, const std::string& units);

  bool has_value(const std::string& name) const;  // a value written with write(name, scalar)
  bool has_array(const std::string& name) const;  // an array (a Mat3 too)
  double read_double(const std::string& name) const;
  std::int64_t read_int(const std::string& name) const;
  Mat3 read_mat3(const std::string& name) const;
  std::vector<double> read_doubles(const std::string& name, std::size_t n) const;

 private:
  std::int64_t group_;
};

}  // namespace qs
