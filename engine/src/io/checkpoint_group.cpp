#include "quicksand/io/checkpoint_group.hpp"

#include <type_traits>

#include "quicksand/io/hdf5.hpp"

namespace qs {

static_assert(std::is_same_v<hid_t, std::int64_t>, "CheckpointGroup holds a hid_t as an int64");

void CheckpointGroup::write(const std::string& name, double value) { h5::write_attr(group_, name, value); }

void CheckpointGroup::write(const std::string& name, std::int64_t value) { h5::write_attr(group_, name, value); }

void CheckpointGroup::write(const std::string& name, const Mat3& m, const std::string& units) {
  h5::write_mat3(group_, name, m, units);
}

void CheckpointGroup::write(const std::string& name, const double* values, std::size_t n, const std::string& units) {
  h5::write_doubles(group_, name, values, {static_cast<hsize_t>(n)}, units);
}

bool CheckpointGroup::has_value(const std::string& name) const { return h5::has_attr(group_, name); }

bool CheckpointGroup::has_array(const std::string& name) const { return h5::exists(group_, name); }

double CheckpointGroup::read_double(const std::string& name) const { return h5::read_attr_double(group_, name); }

std::int64_t CheckpointGroup::read_int(const std::string& name) const { return h5::read_attr_int(group_, name); }

Mat3 CheckpointGroup::read_mat3(const std::string& name) const { return h5::read_mat3(group_, name); }

std::vector<double> CheckpointGroup::read_doubles(const std::string& name, std::size_t n) const {
  return h5::read_doubles(group_, name, {static_cast<hsize_t>(n)});
}

}  // namespace qs
