// Hostile input to the two readers: every malformed, absurd or malicious
// sample file or config must be rejected with one qs::Error, on one line,
// naming the problem, and without allocating what the input merely claims.
// Each case found by review or by the fuzz targets (fuzz/) is kept here.
// Valid but unusual files (float32, big-endian, compressed) must still load.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "quicksand/config/run_config.hpp"
#include "quicksand/io/hdf5.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/files/series.hpp"
#include "quicksand/files/snapshot.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// ------------------------------------------------------------------ helpers

// The message of the qs::Error thrown by f (a test failure if none is thrown;
// any other exception type fails the test through GoogleTest).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const qs::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the input was accepted";
  return "";
}

void expect_one_line_naming(const std::string& msg, const std::string& needle) {
  EXPECT_FALSE(msg.empty());
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  EXPECT_NE(msg.find(needle), std::string::npos) << "message does not mention '" << needle << "': " << msg;
  // Kept in the XML report (--gtest_output=xml): the messages a user sees.
  static std::string test;
  static int count = 0;
  const std::string current = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  if (current != test) {
    test = current;
    count = 0;
  }
  ::testing::Test::RecordProperty("message" + (count++ ? std::to_string(count) : std::string()), msg);
}

const double kSide = 20 * 0.3e-3;

// A minimal hand-made sample: cubic cell, three far-apart spheres. A test
// changes the fields, skips datasets and adds its own through `extra`.
struct Sample {
  Mat3 h = kSide * Mat3::Identity();
  std::vector<Vec3> x = {kSide * Vec3(0.1, 0.5, 0.3), kSide * Vec3(0.3, 0.5, 0.4), kSide * Vec3(0.5, 0.5, 0.5)};
  std::vector<double> r = {0.15e-3, 0.14e-3, 0.16e-3};
  std::set<std::string> skip;

  void write(const std::string& path, const std::function<void(hid_t file)>& extra = {}) const {
    h5::Handle f = h5::create_file(path);
    h5::Handle cell = h5::create_group(f, "cell");
    h5::Handle particles = h5::create_group(f, "particles");
    if (!skip.count("cell/h")) h5::write_mat3(f, "cell/h", h);
    if (!skip.count("particles/position")) h5::write_vec3s(f, "particles/position", x);
    if (!skip.count("particles/radius")) h5::write_doubles(f, "particles/radius", r.data(), {r.size()});
    if (extra) extra(f);
  }
};

// A dataset of the given file type, shape and (optionally) data in memory type.
void write_typed(hid_t parent, const std::string& name, hid_t file_type, const std::vector<hsize_t>& dims,
                 hid_t mem_type = -1, const void* data = nullptr, hid_t dcpl = H5P_DEFAULT) {
  h5::Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  h5::Handle set(H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  ASSERT_GE(set.id(), 0) << name;
  if (data) {
    ASSERT_GE(H5Dwrite(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0) << name;
  }
}

std::string load_error(const std::string& path) {
  return error_of([&] {
    Stepper stepper;
    (void)load_sample(path, EngineSettings{}, stepper);
  });
}

class HostileSample : public ::testing::Test {
 protected:
  TempDir dir{"hostile"};
  std::string path = dir.file("sample.h5");
  Sample sample;

  void expect_rejected(const std::string& needle) { expect_one_line_naming(load_error(path), needle); }
  void expect_loads() {
    try {
      Stepper stepper;
      const System s = load_sample(path, EngineSettings{}, stepper);
      EXPECT_EQ(s.particles.size(), sample.r.size());
    } catch (const Error& e) {
      ADD_FAILURE() << "valid sample rejected: " << e.what();
    }
  }

  // A complete engine-written sample with contacts (32 spheres, dense): the
  // starting point of the contact cases, which then replace one dataset.
  void write_full() {
    PackingSpec ps;
    System s = dense_packing(glass(0.5, 0.05, 5e12), with_law("mindlin_deresiewicz"), ps, 0.2);
    Stepper stepper;
    stepper.initialize(s);
    ASSERT_GT(s.neighbors.size(), 10u);
    h5::Handle f = h5::create_file(path);
    write_state(f, s, "{}");
  }
  // Replaces (or adds) a dataset of a written file.
  void replace(const std::string& name, const std::function<void(hid_t file)>& write) {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(f.id(), 0);
    if (h5::exists(f, name)) {
      ASSERT_GE(H5Ldelete(f, name.c_str(), H5P_DEFAULT), 0);
    }
    write(f);
  }
  std::vector<std::int64_t> read_pairs() {
    h5::Handle f = h5::open_file(path);
    const auto m = h5::dims_of(f, "contacts/pairs")[0];
    return h5::read_int64s(f, "contacts/pairs", {m, 2});
  }
  std::vector<std::int64_t> read_shift() {
    h5::Handle f = h5::open_file(path);
    const auto m = h5::dims_of(f, "contacts/shift")[0];
    return h5::read_int64s(f, "contacts/shift", {m, 3});
  }
  void replace_int64s(const std::string& name, const std::vector<std::int64_t>& v, const std::vector<hsize_t>& dims) {
    replace(name, [&](hid_t f) { h5::write_int64s(f, name, v.data(), dims); });
  }
};

// ------------------------------------------------------------- valid files

TEST_F(HostileSample, ValidMinimalSampleLoads) {
  sample.write(path);
  expect_loads();
}

TEST_F(HostileSample, ValidFullSampleLoads) {
  write_full();
  Stepper stepper;
  const System s = load_sample(path, EngineSettings{}, stepper);
  EXPECT_EQ(s.particles.size(), 32u);
}

TEST_F(HostileSample, Float32AndBigEndianAndCompressedDatasetsLoad) {
  sample.skip = {"particles/radius", "particles/position"};
  sample.write(path, [&](hid_t f) {
    const float r32[3] = {0.15e-3f, 0.14e-3f, 0.16e-3f};
    write_typed(f, "particles/radius", H5T_IEEE_F32LE, {3}, H5T_NATIVE_FLOAT, r32);
    std::vector<double> flat;
    for (const Vec3& v : sample.x) flat.insert(flat.end(), {v[0], v[1], v[2]});
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t chunk[2] = {2, 3};
    H5Pset_chunk(dcpl, 2, chunk);
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 6);
    write_typed(f, "particles/position", H5T_IEEE_F64BE, {3, 3}, H5T_NATIVE_DOUBLE, flat.data(), dcpl);
  });
  expect_loads();
}

// ------------------------------------------------------------- wrong shapes

TEST_F(HostileSample, CellOfWrongShape) {
  sample.skip = {"cell/h"};
  sample.write(path, [](hid_t f) {
    const double h[6] = {1, 0, 0, 1, 0, 0};
    h5::write_doubles(f, "cell/h", h, {3, 2});
  });
  expect_rejected("cell/h has shape (3 x 2), expected (3 x 3)");
}

TEST_F(HostileSample, ScalarCell) {
  sample.skip = {"cell/h"};
  sample.write(path, [](hid_t f) {
    h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    h5::Handle set(H5Dcreate2(f, "cell/h", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  });
  expect_rejected("cell/h has shape (), expected (3 x 3)");
}

TEST_F(HostileSample, TwoDimensionalRadius) {
  sample.skip = {"particles/radius"};
  sample.write(path, [&](hid_t f) { h5::write_doubles(f, "particles/radius", sample.r.data(), {3, 1}); });
  expect_rejected("particles/radius has shape (3 x 1), expected one dimension");
}

TEST_F(HostileSample, PositionsOfWrongShape) {
  sample.skip = {"particles/position"};
  sample.write(path, [](hid_t f) {
    const double x[6] = {1e-3, 1e-3, 2e-3, 2e-3, 3e-3, 3e-3};
    h5::write_doubles(f, "particles/position", x, {3, 2});
  });
  expect_rejected("particles/position has shape (3 x 2), expected (3 x 3)");
}

TEST_F(HostileSample, FewerPositionsThanRadii) {
  sample.skip = {"particles/position"};
  sample.write(path, [&](hid_t f) {
    h5::write_vec3s(f, "particles/position", {sample.x[0], sample.x[1]});
  });
  expect_rejected("particles/position has shape (2 x 3), expected (3 x 3)");
}

TEST_F(HostileSample, NullDataspaceRadius) {
  sample.skip = {"particles/radius"};
  sample.write(path, [](hid_t f) {
    h5::Handle space(H5Screate(H5S_NULL), H5Sclose);
    h5::Handle set(H5Dcreate2(f, "particles/radius", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
  });
  expect_rejected("particles/radius has an empty (null) dataspace");
}

TEST_F(HostileSample, MissingRadius) {
  sample.skip = {"particles/radius"};
  sample.write(path);
  expect_rejected("missing dataset particles/radius");
}

// -------------------------------------------------------------- wrong types

TEST_F(HostileSample, IntegerRadius) {
  sample.skip = {"particles/radius"};
  sample.write(path, [](hid_t f) {
    const std::int64_t r[3] = {1, 1, 1};
    h5::write_int64s(f, "particles/radius", r, {3});
  });
  expect_rejected("particles/radius has integer values, expected floating-point");
}

TEST_F(HostileSample, StringCell) {
  sample.skip = {"cell/h"};
  sample.write(path, [](hid_t f) {
    h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, 8);
    const char text[9 * 8 + 1] = "1.0     0.0     0.0     0.0     1.0     0.0     0.0     0.0     1.0     ";
    write_typed(f, "cell/h", type, {3, 3}, type, text);
  });
  expect_rejected("cell/h has string values, expected floating-point");
}

TEST_F(HostileSample, CompoundPositions) {
  sample.skip = {"particles/position"};
  sample.write(path, [](hid_t f) {
    h5::Handle type(H5Tcreate(H5T_COMPOUND, 8), H5Tclose);
    H5Tinsert(type, "x", 0, H5T_NATIVE_DOUBLE);
    const double x[9] = {1e-3, 1e-3, 1e-3, 2e-3, 2e-3, 2e-3, 3e-3, 3e-3, 3e-3};
    write_typed(f, "particles/position", type, {3, 3}, type, x);
  });
  expect_rejected("particles/position has compound values, expected floating-point");
}

// ----------------------------------------------------- non-finite and unphysical values

TEST_F(HostileSample, NaNPosition) {
  sample.x[1][2] = std::numeric_limits<double>::quiet_NaN();
  sample.write(path);
  expect_rejected("particles/position holds NaN or infinite values");
}

TEST_F(HostileSample, InfiniteRadius) {
  sample.r[0] = std::numeric_limits<double>::infinity();
  sample.write(path);
  expect_rejected("particles/radius holds NaN or infinite values");
}

TEST_F(HostileSample, NaNInCell) {
  sample.h(1, 2) = std::numeric_limits<double>::quiet_NaN();
  sample.write(path);
  expect_rejected("cell/h holds NaN or infinite values");
}

TEST_F(HostileSample, NegativeRadius) {
  sample.r[1] = -0.14e-3;
  sample.write(path);
  expect_rejected("radius of particle 1 is not positive (-0.00014)");
}

TEST_F(HostileSample, ZeroRadius) {
  sample.r[2] = 0.0;
  sample.write(path);
  expect_rejected("radius of particle 2 is not positive");
}

TEST_F(HostileSample, RadiusSoSmallTheMassUnderflows) {
  sample.r[0] = 1e-120;
  sample.write(path);
  expect_rejected("radius of particle 0 (1e-120 m) gives a zero or infinite mass");
}

TEST_F(HostileSample, RadiusSoLargeTheMassOverflows) {
  sample.r[1] = 1e200;
  sample.write(path);
  expect_rejected("radius of particle 1 (1e+200 m) gives a zero or infinite mass");
}

TEST_F(HostileSample, TinyParticlesInAHugeCellDoNotAllocateBins) {
  // 1 m of cell per 1e-9 m of particle: the cell list would want 1e27 bins.
  sample.h = Mat3::Identity();
  sample.x = {Vec3(0.1, 0.2, 0.3), Vec3(0.6, 0.7, 0.8)};
  sample.r = {1e-9, 1e-9};
  sample.write(path);
  expect_loads();
}

TEST_F(HostileSample, ParticleOutsideTheCell) {
  sample.x[2] = kSide * Vec3(0.5, 3.0, 0.5);
  sample.write(path);
  expect_rejected("particle 2 lies outside the cell");
}

TEST_F(HostileSample, PositionOverflowingFractionalCoordinates) {
  // Finite Cartesian values whose fractional coordinates overflow (inf, and
  // inf - inf = NaN, which compares false with every bound).
  sample.h << 1e-3, 1e-3, 0, 0, 1e-3, 0, 0, 0, 1e-3;
  sample.x[0] = Vec3(1e306, 1e306, 0);
  sample.write(path);
  expect_rejected("particle 0 lies outside the cell");
}

TEST_F(HostileSample, SingularCell) {
  sample.h << 1e-3, 2e-3, 0, 1e-3, 2e-3, 0, 0, 0, 1e-3;  // rows 0 and 1 equal
  sample.write(path);
  expect_rejected("cell/h: cell: h is singular or left-handed");
}

TEST_F(HostileSample, LeftHandedCell) {
  sample.h = kSide * Mat3::Identity();
  sample.h(2, 2) = -kSide;
  sample.write(path);
  expect_rejected("cell/h: cell: h is singular or left-handed");
}

// ---------------------------------------------------------------- absurd sizes

TEST_F(HostileSample, RadiusClaimingABillionParticles) {
  // Declared, never written: the file is tiny and reading it would return
  // fill values. Rejected from the shape alone, nothing allocated.
  sample.skip = {"particles/radius"};
  sample.write(path, [](hid_t f) { write_typed(f, "particles/radius", H5T_IEEE_F64LE, {1'000'000'000}); });
  EXPECT_LT(std::filesystem::file_size(path), 20'000u);
  expect_rejected("particles/radius holds 1000000000 particles (allowed 1..50000000)");
}

TEST_F(HostileSample, RadiusClaimingAMillionUnstoredValues) {
  // Under the particle limit, but the file does not hold the data.
  sample.skip = {"particles/radius"};
  sample.write(path, [](hid_t f) { write_typed(f, "particles/radius", H5T_IEEE_F64LE, {1'000'000}); });
  expect_rejected("particles/radius claims 1000000 values (8000000 bytes) but the file stores only 0 bytes");
}

TEST_F(HostileSample, ChunkLargerThanTheLimit) {
  sample.skip = {"particles/radius"};
  sample.write(path, [](hid_t f) {
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t chunk[1] = {hsize_t(1) << 24};  // 128 MiB of doubles
    H5Pset_chunk(dcpl, 1, chunk);
    const hsize_t dims[1] = {3}, maxdims[1] = {H5S_UNLIMITED};
    h5::Handle space(H5Screate_simple(1, dims, maxdims), H5Sclose);
    h5::Handle set(H5Dcreate2(f, "particles/radius", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                   H5Dclose);
    ASSERT_GE(set.id(), 0);
  });
  expect_rejected("particles/radius has chunks larger than 64 MiB");
}

TEST_F(HostileSample, ContactPairsClaimingTwoBillionRows) {
  sample.write(path, [](hid_t f) {
    h5::Handle g = h5::create_group(f, "contacts");
    write_typed(f, "contacts/pairs", H5T_STD_I64LE, {2'000'000'000, 2});
  });
  expect_rejected("contacts/pairs holds 2000000000 pairs (allowed 0..1000000000)");
}

TEST_F(HostileSample, ContactPairsClaimingUnstoredRows) {
  sample.write(path, [](hid_t f) {
    h5::Handle g = h5::create_group(f, "contacts");
    write_typed(f, "contacts/pairs", H5T_STD_I64LE, {10'000'000, 2});
  });
  expect_rejected("contacts/pairs claims 20000000 values (160000000 bytes) but the file stores only 0 bytes");
}

TEST_F(HostileSample, ShapeWhoseElementCountOverflows) {
  // (2^62 + 1) x 4 elements wrap to 4 in 64 bits: a 4-element buffer would
  // then receive the whole extent. Chunked, so HDF5 accepts the shape.
  h5::Handle f = h5::create_file(path);
  h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  const hsize_t chunk[2] = {1, 4};
  H5Pset_chunk(dcpl, 2, chunk);
  const hsize_t big = (hsize_t(1) << 62) + 1;
  write_typed(f, "x", H5T_IEEE_F64LE, {big, 4}, -1, nullptr, dcpl);
  const std::string msg = error_of([&] { (void)h5::read_doubles(f, "x", {big, 4}); });
  expect_one_line_naming(msg, "dataset x has shape (4611686018427387905 x 4), too large to read");
}

TEST_F(HostileSample, ScalarSnapshotAndSeriesLengths) {
  // dims_of(...)[0] on a rank-0 dataset read past the end of an empty vector.
  h5::Handle f = h5::create_file(path);
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  for (const char* name : {"radius", "step"})
    h5::Handle(H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  h5::write_attr(f, "step", std::int64_t(0));
  for (const char* name : {"time", "eps_dev", "RF"}) h5::write_attr(f, name, 0.0);
  h5::write_mat3(f, "h", Mat3::Identity());
  expect_one_line_naming(error_of([&] { (void)read_snapshot(f); }),
                         "dataset radius has shape (), expected one dimension");
  expect_one_line_naming(error_of([&] {
                           Series s;
                           s.read(f);
                         }),
                         "dataset step has shape (), expected one dimension");
}

// ------------------------------------------------------------------ contacts

TEST_F(HostileSample, PairIndexOutOfRange) {
  write_full();
  auto pairs = read_pairs();
  pairs.back() = 32;  // N = 32
  replace_int64s("contacts/pairs", pairs, {pairs.size() / 2, 2});
  expect_rejected("is not a valid pair i < j < N");
}

TEST_F(HostileSample, NegativePairIndex) {
  write_full();
  auto pairs = read_pairs();
  pairs[0] = -1;
  replace_int64s("contacts/pairs", pairs, {pairs.size() / 2, 2});
  expect_rejected("contacts/pairs row 0 is not a valid pair i < j < N");
}

TEST_F(HostileSample, PairWithIGreaterThanJ) {
  write_full();
  auto pairs = read_pairs();
  std::swap(pairs[0], pairs[1]);
  replace_int64s("contacts/pairs", pairs, {pairs.size() / 2, 2});
  expect_rejected("contacts/pairs row 0 is not a valid pair i < j < N");
}

TEST_F(HostileSample, UnsortedPairs) {
  write_full();
  auto pairs = read_pairs();
  auto shift = read_shift();
  const std::size_t last = pairs.size() / 2 - 1;
  // Swap the first and last rows (pairs and shifts together).
  std::swap(pairs[0], pairs[2 * last]);
  std::swap(pairs[1], pairs[2 * last + 1]);
  for (int a = 0; a < 3; ++a) std::swap(shift[a], shift[3 * last + a]);
  replace_int64s("contacts/pairs", pairs, {last + 1, 2});
  replace_int64s("contacts/shift", shift, {last + 1, 3});
  expect_rejected("contacts/pairs are not sorted (row 1");
}

TEST_F(HostileSample, UnsortedSecondIndexWithinOneParticle) {
  write_full();
  auto pairs = read_pairs();
  auto shift = read_shift();
  // Rows 0 and 1 both belong to particle 0 in a dense packing: swap them.
  ASSERT_EQ(pairs[0], pairs[2]);
  std::swap(pairs[1], pairs[3]);
  for (int a = 0; a < 3; ++a) std::swap(shift[a], shift[3 + a]);
  replace_int64s("contacts/pairs", pairs, {pairs.size() / 2, 2});
  replace_int64s("contacts/shift", shift, {shift.size() / 3, 3});
  expect_rejected("contacts/pairs are not sorted (row 1");
}

TEST_F(HostileSample, DuplicatePair) {
  write_full();
  auto pairs = read_pairs();
  auto shift = read_shift();
  pairs[2] = pairs[0];
  pairs[3] = pairs[1];
  for (int a = 0; a < 3; ++a) shift[3 + a] = shift[a];
  replace_int64s("contacts/pairs", pairs, {pairs.size() / 2, 2});
  replace_int64s("contacts/shift", shift, {shift.size() / 3, 3});
  expect_rejected("contacts/pairs row 1 repeats the previous pair");
}

TEST_F(HostileSample, ShiftOutOfRange) {
  write_full();
  auto shift = read_shift();
  shift[4] = std::numeric_limits<std::int64_t>::min();  // std::abs of this was undefined behaviour
  replace_int64s("contacts/shift", shift, {shift.size() / 3, 3});
  expect_rejected("contacts/shift row 1 is out of range");
}

TEST_F(HostileSample, BadContactMode) {
  write_full();
  const auto m = read_pairs().size() / 2;
  replace("contacts/mode", [&](hid_t f) {
    std::vector<std::int8_t> mode(m, 0);
    mode[m - 1] = 7;
    h5::write_int8s(f, "contacts/mode", mode.data(), {m});
  });
  expect_rejected("is not 0, 1 or 2");
}

TEST_F(HostileSample, FloatingPointPairs) {
  write_full();
  const auto pairs = read_pairs();
  replace("contacts/pairs", [&](hid_t f) {
    std::vector<double> d(pairs.begin(), pairs.end());
    h5::write_doubles(f, "contacts/pairs", d.data(), {pairs.size() / 2, 2});
  });
  expect_rejected("contacts/pairs has floating-point values, expected integer");
}

TEST_F(HostileSample, MissingShiftsForPairs) {
  write_full();
  h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  ASSERT_GE(H5Ldelete(f, "contacts/shift", H5P_DEFAULT), 0);
  f = h5::Handle();
  expect_rejected("missing dataset contacts/shift");
}

TEST_F(HostileSample, SingularReferenceCell) {
  write_full();
  replace("contacts/reference_h", [](hid_t f) { h5::write_mat3(f, "contacts/reference_h", Mat3::Zero()); });
  expect_rejected("contacts/reference_h: cell: h is singular or left-handed");
}

TEST_F(HostileSample, NaNContactHistory) {
  write_full();
  const auto m = read_pairs().size() / 2;
  replace("contacts/t_star", [&](hid_t f) {
    std::vector<double> t(m, 0.0);
    t[0] = std::numeric_limits<double>::infinity();
    h5::write_doubles(f, "contacts/t_star", t.data(), {m});
  });
  expect_rejected("contacts/t_star holds NaN or infinite values");
}

// ---------------------------------------------------------------- attributes

TEST_F(HostileSample, StepAttributeWithManyValues) {
  // Read into one int64 this used to overflow the stack.
  sample.write(path, [](hid_t f) {
    const hsize_t dims[1] = {100};
    h5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    h5::Handle attr(H5Acreate2(f, "step", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    std::vector<std::int64_t> v(100, 7);
    H5Awrite(attr, H5T_NATIVE_INT64, v.data());
  });
  expect_rejected("attribute step has shape (100), expected a single value");
}

TEST_F(HostileSample, NegativeStepAttribute) {
  sample.write(path, [](hid_t f) { h5::write_attr(f, "step", std::int64_t(-5)); });
  expect_rejected("attribute step is negative (-5)");
}

TEST_F(HostileSample, StringStepAttribute) {
  sample.write(path, [](hid_t f) { h5::write_attr(f, "step", std::string("12")); });
  expect_rejected("attribute step has a string value, expected integer");
}

TEST_F(HostileSample, NaNTimeAttribute) {
  sample.write(path, [](hid_t f) { h5::write_attr(f, "time", std::numeric_limits<double>::quiet_NaN()); });
  expect_rejected("attribute time must be finite and >= 0");
}

// ------------------------------------------------------ links and external data

TEST_F(HostileSample, ExternalLink) {
  const std::string other = dir.file("other.h5");
  sample.write(other);
  sample.skip = {"particles/radius"};
  sample.write(path, [&](hid_t f) {
    ASSERT_GE(H5Lcreate_external(other.c_str(), "/particles/radius", f, "particles/radius", H5P_DEFAULT,
                                 H5P_DEFAULT),
              0);
  });
  expect_rejected("particles/radius is an external or user-defined link");
}

TEST_F(HostileSample, DataInAnExternalRawFile) {
  // The bytes of another file (e.g. a secret) read in as radii.
  const std::string raw = dir.file("raw.bin");
  {
    std::ofstream out(raw, std::ios::binary);
    const double r[3] = {1e-4, 1e-4, 1e-4};
    out.write(reinterpret_cast<const char*>(r), sizeof r);
  }
  sample.skip = {"particles/radius"};
  sample.write(path, [&](hid_t f) {
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    ASSERT_GE(H5Pset_external(dcpl, raw.c_str(), 0, 3 * sizeof(double)), 0);
    write_typed(f, "particles/radius", H5T_IEEE_F64LE, {3}, -1, nullptr, dcpl);
  });
  expect_rejected("particles/radius keeps its data in an external file");
}

TEST_F(HostileSample, UnsupportedFilter) {
  sample.skip = {"particles/radius"};
  sample.write(path, [&](hid_t f) {
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t chunk[1] = {3};
    H5Pset_chunk(dcpl, 1, chunk);
    H5Pset_scaleoffset(dcpl, H5Z_SO_FLOAT_DSCALE, 6);
    write_typed(f, "particles/radius", H5T_IEEE_F64LE, {3}, H5T_NATIVE_DOUBLE, sample.r.data(), dcpl);
  });
  expect_rejected("particles/radius uses unsupported HDF5 filter 6");
}

// ------------------------------------------------------------- corrupt files

TEST_F(HostileSample, SignatureOnly) {
  {
    std::ofstream out(path, std::ios::binary);
    out << "\x89HDF\r\n\x1a\n";
    out << std::string(64, '\xff');
  }
  const std::string msg = load_error(path);
  expect_one_line_naming(msg, "sample.h5");
}

TEST_F(HostileSample, RunFileWhoseFinalIsADataset) {
  sample.write(path, [](hid_t f) {
    const double x = 1.0;
    h5::write_doubles(f, "final", &x, {1});
  });
  expect_rejected("cannot open group /final");
}

// ------------------------------------------------------------ fuzz findings

// Every input a fuzz target once crashed on (fuzz/regressions/KIND/) must now
// give a clean qs::Error: samples through load_sample, configs through the
// reader of their kind.
std::vector<std::filesystem::path> regressions(const std::string& kind) {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path dir = std::filesystem::path(QUICKSAND_SOURCE_DIR) / "fuzz" / "regressions" / kind;
  if (std::filesystem::exists(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegressions, SamplesFailCleanly) {
  const auto files = regressions("sample");
  EXPECT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    expect_one_line_naming(load_error(f.string()), f.filename().string());
  }
}

// A chunk index claiming 2.3 GB for three radii: rejected from the file size
// before HDF5 allocates the claimed chunk (under ASan that took > 20 s).
TEST(FuzzRegressions, StorageLargerThanTheFileIsRejectedBeforeReading) {
  const auto f = std::filesystem::path(QUICKSAND_SOURCE_DIR) / "fuzz" / "regressions" / "sample" /
                 "deflate_chunk_claims_2GB.h5";
  const std::string msg = load_error(f.string());
  EXPECT_NE(msg.find("particles/radius claims 2298478612 bytes of storage, more than the whole file"),
            std::string::npos)
      << msg;
}

TEST(FuzzRegressions, ConfigsFailCleanly) {
  for (const char* kind : {"run_config", "prepare_config"})
    for (const auto& f : regressions(kind)) {
      SCOPED_TRACE(f.string());
      const std::string msg = error_of([&] {
        if (std::string(kind) == "run_config")
          (void)read_run_config(f.string());
        else
          (void)read_prepare_config(f.string());
      });
      expect_one_line_naming(msg, "config:");
    }
}

// ======================================================================= JSON

std::string run_error(const std::string& text) {
  return error_of([&] { (void)read_run_config_text(text, "run.json"); });
}
std::string prepare_error(const std::string& text) {
  return error_of([&] { (void)read_prepare_config_text(text, "prepare.json"); });
}

const std::string kStop = R"("control": { "type": "none" }, "stop": { "steps": 20 })";

TEST(HostileConfig, ValidConfigsAreRead) {
  const RunConfig r = read_run_config_text("{" + kStop + "}");
  EXPECT_EQ(*r.stop.steps, 20);
  const PrepareConfig p = read_prepare_config_text(R"({ "particles": { "diameters": [3e-4], "counts": [20] } })");
  EXPECT_EQ(p.counts[0], 20);
}

TEST(HostileConfig, WrongTypes) {
  expect_one_line_naming(run_error(R"({ "material": { "friction": "high" }, )" + kStop + "}"),
                         "'material.friction' must be a number");
  expect_one_line_naming(run_error(R"({ "material": { "friction": null }, )" + kStop + "}"),
                         "'material.friction' must be a number");
  expect_one_line_naming(run_error(R"({ "control": { "type": "none" }, "stop": { "steps": 2.5 } })"),
                         "'stop.steps' must be an integer");
  expect_one_line_naming(run_error(R"({ "control": { "type": "none" }, "stop": { "converged": "yes" } })"),
                         "'stop.converged' must be true or false");
  expect_one_line_naming(run_error(R"({ "material": [0.5], )" + kStop + "}"), "'material' must be an object");
  expect_one_line_naming(run_error(R"({ "contact": { "tangential": 1 }, )" + kStop + "}"),
                         "'contact.tangential' must be a string");
  expect_one_line_naming(run_error(R"({ "control": { "type": "strain_rate", "rates": 5 }, "stop": { "steps": 1 } })"),
                         "'control.rates' must be an array of 3 numbers");
  expect_one_line_naming(
      run_error(R"({ "control": { "type": "strain_rate", "rates": [1, "a", 2] }, "stop": { "steps": 1 } })"),
      "'control.rates' must hold only numbers");
  expect_one_line_naming(run_error(R"({ "meta": [1, 2], )" + kStop + "}"), "'meta' must be an object");
}

TEST(HostileConfig, CyclicAndDrainedLoadings) {
  const auto cyclic = [](const std::string& keys, const std::string& rest = "") {
    return run_error(R"({ "control": { "type": "cyclic_undrained")" + keys + " }" + rest + " }");
  };
  expect_one_line_naming(cyclic(""), "'control.csr' is required");
  expect_one_line_naming(cyclic(R"(, "csr": -0.1)"), "'control.csr'");
  expect_one_line_naming(cyclic(R"(, "csr": 0.1, "path": "torsion")"), "'control.path' must be");
  expect_one_line_naming(cyclic(R"(, "csr": 0.1, "max_cycles": 0)"), "'control.max_cycles'");
  expect_one_line_naming(cyclic(R"(, "csr": 0.1, "liquefaction": { "double_amplitude": "5%" })"),
                         "'control.liquefaction.double_amplitude' must be a number");
  expect_one_line_naming(cyclic(R"(, "csr": 0.1, "liquefaction": { "strain": 0.05 })"),
                         "control.liquefaction.strain");
  expect_one_line_naming(cyclic(R"(, "csr": 0.1)", R"(, "output": { "every_strain": 0.001 })"),
                         "'output.every_strain' cannot space a cyclic_undrained run's outputs");
  // A cyclic test ends by itself: no stop criterion needed.
  EXPECT_NO_THROW((void)read_run_config_text(R"({ "control": { "type": "cyclic_undrained", "csr": 0.1 } })"));

  const auto drained = [](const std::string& keys, const std::string& rest = "") {
    return run_error(R"({ "control": { "type": "drained")" + keys + " }" + rest + " }");
  };
  expect_one_line_naming(drained(R"(, "axial_strain": 0.1)"), "'control.lateral_stress' is required");
  expect_one_line_naming(drained(R"(, "lateral_stress": 1e5, "axial_rate": 0, "axial_strain": 0.1)"),
                         "'control.axial_rate' must not be zero");
  expect_one_line_naming(drained(R"(, "lateral_stress": 1e5, "servo": { "gain": 2 }, "axial_strain": 0.1)"),
                         "'control.servo.gain'");
  // Without its end strain a drained test needs a stop criterion.
  expect_one_line_naming(drained(R"(, "lateral_stress": 1e5)"), "'stop' needs at least one of");
  EXPECT_NO_THROW((void)read_run_config_text(
      R"({ "control": { "type": "drained", "lateral_stress": 1e5, "axial_strain": 0.1 } })"));
  expect_one_line_naming(run_error(R"({ "control": { "type": "cyclic" }, "stop": { "steps": 1 } })"),
                         "'control.type' must be one of strain_rate, stress, mixed, none, cyclic_undrained, drained");
}

TEST(HostileConfig, TopLevelNotAnObject) {
  expect_one_line_naming(run_error("[1, 2, 3]"), "top level must be an object");
  expect_one_line_naming(prepare_error("\"particles\""), "top level must be an object");
}

TEST(HostileConfig, HugeExponentIsNotInfinity) {
  // nlohmann reports 1e999 as out_of_range, which used to escape as a
  // non-qs exception.
  expect_one_line_naming(run_error(R"({ "material": { "friction": 1e999 }, )" + kStop + "}"),
                         "run.json is not valid JSON: number overflow parsing '1e999'");
  expect_one_line_naming(
      run_error(R"({ "control": { "type": "strain_rate", "rates": [-1e999, 0, 0] }, "stop": { "steps": 1 } })"),
      "number overflow parsing '-1e999'");
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [1e400] } })"),
                         "number overflow parsing '1e400'");
}

TEST(HostileConfig, NaNAndInfinityLiteralsAreNotJson) {
  expect_one_line_naming(run_error(R"({ "material": { "friction": NaN }, )" + kStop + "}"),
                         "run.json is not valid JSON: parse error");
  expect_one_line_naming(run_error(R"({ "material": { "friction": Infinity }, )" + kStop + "}"),
                         "run.json is not valid JSON: parse error");
}

TEST(HostileConfig, DeepNesting) {
  std::string deep = "{" + kStop + R"(, "meta": )";
  for (int i = 0; i < 100; ++i) deep += R"({"a": )";
  deep += "1";
  for (int i = 0; i < 100; ++i) deep += "}";
  deep += "}";
  expect_one_line_naming(run_error(deep), "run.json nests deeper than 64 levels");
  // Far deeper than any stack could recurse: still one clean error.
  const std::string abyss = std::string(1'000'000, '[') + std::string(1'000'000, ']');
  expect_one_line_naming(run_error(abyss), "nests deeper than 64 levels");
  // Moderate nesting in meta is fine.
  EXPECT_NO_THROW(read_run_config_text("{" + kStop + R"(, "meta": {"a": {"b": [[{"c": 1}]]}} })"));
}

TEST(HostileConfig, DuplicateKeys) {
  expect_one_line_naming(run_error(R"({ "control": { "type": "none" }, "stop": { "steps": 20 }, "stop": { "time": 1 } })"),
                         "run.json has a duplicate key 'stop'");
  expect_one_line_naming(run_error(R"({ "material": { "friction": 0.5, "friction": 0.9 }, )" + kStop + "}"),
                         "duplicate key 'material.friction'");
  expect_one_line_naming(run_error("{" + kStop + R"(, "meta": { "runs": [ { "id": 1, "id": 2 } ] } })"),
                         "duplicate key 'meta.runs.id'");
}

TEST(HostileConfig, CountsAddingToATrillionParticles) {
  std::string diameters = "[", counts = "[";
  for (int i = 0; i < 20'000; ++i) {
    diameters += (i ? ", " : "") + std::string("3e-4");
    counts += (i ? ", " : "") + std::string("50000000");
  }
  const std::string text = R"({ "particles": { "diameters": )" + diameters + "], \"counts\": " + counts + "] } }";
  expect_one_line_naming(prepare_error(text),
                         "'particles.counts' add up to 1000000000000 particles, more than the limit of 50000000");
}

TEST(HostileConfig, AbsurdCounts) {
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [1e12] } })"),
                         "'particles.counts' values must be in [0, 5e+07]");
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [-20] } })"),
                         "'particles.counts' values must be in [0, 5e+07]");
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [20.5] } })"),
                         "'particles.counts' must hold whole numbers");
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4, 2e-4], "counts": [20] } })"),
                         "'particles.counts' must be an array of 2 numbers");
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [-3e-4], "counts": [20] } })"),
                         "'particles.diameters' values must be in");
}

TEST(HostileConfig, IntegersBeyondRange) {
  // 2^64 - 1 would wrap to -1 as int64.
  expect_one_line_naming(
      prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [20] }, "seed": 18446744073709551615 })"),
      "'seed' must be in [0, 9223372036854775807]");
  // Beyond uint64: parsed as a double, so not an integer.
  expect_one_line_naming(prepare_error(R"({ "particles": { "diameters": [3e-4], "counts": [20] },
                                            "seed": 100000000000000000000000000000 })"),
                         "'seed' must be an integer");
  expect_one_line_naming(run_error(R"({ "threads": 0, )" + kStop + "}"), "'threads' must be in [1, 1024]");
}

TEST(HostileConfig, MalformedText) {
  expect_one_line_naming(run_error(""), "run.json is not valid JSON");
  expect_one_line_naming(run_error(R"({ "stop": { "steps": 20 )"), "run.json is not valid JSON");
  expect_one_line_naming(run_error("{ \"meta\": { \"x\": \"\xff\xfe\" }, " + kStop + " }"),
                         "run.json is not valid JSON: parse error at line 1, column 19: syntax error while parsing "
                         "value - invalid string: ill-formed UTF-8 byte; last read: '\"\\xff'");
  expect_one_line_naming(run_error(std::string("{ \"stop\"\0: 1 }", 14)), "run.json is not valid JSON");
}

TEST(HostileConfig, UnknownKey) {
  expect_one_line_naming(run_error(R"({ "material": { "frction": 0.5 }, )" + kStop + "}"),
                         "unknown key 'material.frction'");
}

TEST(HostileConfig, ControlCharactersAreNotEchoed) {
  // A key or value with a terminal escape sequence (ESC [ 2 J clears the screen).
  expect_one_line_naming(run_error(R"({ "\u001b[2J": 1, )" + kStop + "}"), "unknown key '\\x1b[2J'");
  expect_one_line_naming(run_error(R"({ "control": { "type": "none\u001b]0;x\u0007" }, "stop": { "steps": 1 } })"),
                         "(got \"none\\x1b]0;x\\x07\")");
  expect_one_line_naming(run_error(R"({ "material": { "friction": 0.5 }, "a\nb": 1, )" + kStop + "}"),
                         "unknown key 'a\\x0ab'");
}

TEST(HostileConfig, HugeFile) {
  TempDir dir("hostile_json");
  const std::string path = dir.file("huge.json");
  {
    std::ofstream out(path);
    out << "{" << kStop << R"(, "meta": { "pad": ")" << std::string(17u << 20, 'x') << "\" } }";
  }
  expect_one_line_naming(error_of([&] { (void)read_run_config(path); }), "more than the limit of 16777216");
}

}  // namespace
}  // namespace qs::test
