// The file checksum (io/checksum.hpp): a sealed file verifies; a changed
// value, a removed row, a changed or removed attribute, a renamed or added
// object each fail; a file without one is `absent`. (Its definition is
// checked against an independent implementation in
// tests/python/test_engine_checksum.py.) And the walk in a child process
// that keeps a file on which HDF5 loops, or crashes, from hanging or
// killing a run.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>

#include "quicksand/files/checkpoint.hpp"
#include "quicksand/io/checksum.hpp"
#include "quicksand/io/hdf5.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

// A small file of the kinds the engine writes: groups, doubles, integers,
// int8s, string and numeric attributes.
void fill(hid_t file, double x = 1.5, hsize_t rows = 4) {
  h5::write_attr(file, "config", std::string("{}"));
  h5::write_attr(file, "threads", std::int64_t{2});
  h5::Handle g = h5::create_group(file, "series");
  std::vector<double> v(rows);
  for (hsize_t k = 0; k < rows; ++k) v[k] = x * static_cast<double>(k + 1);
  h5::write_doubles(g, "p", v.data(), {rows});
  const std::int64_t steps[2] = {0, 10};
  h5::write_int64s(g, "step", steps, {2});
  const std::int8_t flags[3] = {0, 1, 2};
  h5::write_int8s(g, "flags", flags, {3});
  h5::write_attr(g, "extra", std::string("a,b"));
}

std::string sealed_file(const TempDir& dir, const std::string& name, double x = 1.5, hsize_t rows = 4) {
  h5::MemoryFile f;
  fill(f, x, rows);
  const std::vector<unsigned char> bytes = sealed_bytes(f);
  const std::string path = dir.file(name);
  std::FILE* out = std::fopen(path.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), out);
  std::fclose(out);
  return path;
}

std::string stored(const std::string& path) {
  h5::Handle f = h5::open_file(path);
  return h5::read_attr_string(f, kChecksumAttribute);
}

TEST(Checksum, ASealedFileVerifies) {
  TempDir dir("checksum");
  const std::string path = sealed_file(dir, "a.h5");
  h5::Handle f = h5::open_file(path);
  EXPECT_EQ(verify_checksum(f), ChecksumStatus::verified);
  EXPECT_EQ(stored(path).substr(0, 7), "sha256:");
  EXPECT_EQ(stored(path).size(), 7u + 64u);
}

TEST(Checksum, TheSameContentGivesTheSameChecksum) {
  TempDir dir("checksum_same");
  EXPECT_EQ(stored(sealed_file(dir, "a.h5")), stored(sealed_file(dir, "b.h5")));
  EXPECT_NE(stored(sealed_file(dir, "a.h5")), stored(sealed_file(dir, "c.h5", 1.5000000000000002)));
  EXPECT_NE(stored(sealed_file(dir, "a.h5")), stored(sealed_file(dir, "d.h5", 1.5, 3)));
}

TEST(Checksum, EveryKindOfEditIsFound) {
  TempDir dir("checksum_edits");
  const std::vector<std::pair<std::string, void (*)(hid_t)>> edits = {
      {"a value", [](hid_t f) {
         h5::Handle set(H5Dopen2(f, "series/p", H5P_DEFAULT), H5Dclose);
         const double v[4] = {1.5, 3.0, 4.5, 6.5};
         H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
       }},
      {"a removed row", [](hid_t f) {
         H5Ldelete(f, "series/p", H5P_DEFAULT);
         h5::Handle g = h5::open_group(f, "series");
         const double v[3] = {1.5, 3.0, 4.5};
         h5::write_doubles(g, "p", v, {3});
       }},
      {"an attribute", [](hid_t f) { h5::write_attr(f, "threads", std::int64_t{3}); }},
      {"a removed attribute", [](hid_t f) { H5Adelete(f, "config"); }},
      {"an added group", [](hid_t f) { h5::create_group(f, "extra"); }},
      {"a renamed dataset", [](hid_t f) { H5Lmove(f, "series/p", f, "series/q", H5P_DEFAULT, H5P_DEFAULT); }},
  };
  for (const auto& [what, edit] : edits) {
    const std::string path = sealed_file(dir, "e.h5");
    {
      h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
      ASSERT_GE(f.id(), 0);
      edit(f);
    }
    h5::Handle f = h5::open_file(path);
    try {
      verify_checksum(f);
      ADD_FAILURE() << what << " was not found";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << what << ": " << e.what();
    }
  }
}

TEST(Checksum, AFileWithoutOneIsAbsentNotAnError) {
  TempDir dir("checksum_absent");
  const std::string path = dir.file("old.h5");
  {
    h5::Handle f = h5::create_file(path);
    fill(f);
  }
  h5::Handle f = h5::open_file(path);
  EXPECT_EQ(verify_checksum(f), ChecksumStatus::absent);
}

TEST(ChecksumWalk, SoundAndDamagedFilesAreTold) {
  TempDir dir("walk");
  const std::string good = sealed_file(dir, "good.h5");
  EXPECT_EQ(walk_in_child(good, 30.0).outcome, ChecksumWalk::Outcome::verified);
  const std::string seed = std::string(QUICKSAND_SOURCE_DIR) + "/fuzz/corpus/checkpoint/strain_rate_24_spheres.h5";
  EXPECT_EQ(walk_in_child(seed, 30.0).outcome, ChecksumWalk::Outcome::verified);
  // A child that dies without an answer (as when HDF5 crashes on a file).
  const ChecksumWalk died = walk_in_child(good, 30.0, [] { ::raise(SIGSEGV); });
  EXPECT_EQ(died.outcome, ChecksumWalk::Outcome::crashed);
  EXPECT_EQ(died.message, "signal " + std::to_string(SIGSEGV));
  std::filesystem::resize_file(good, std::filesystem::file_size(good) / 2);
  EXPECT_EQ(walk_in_child(good, 30.0).outcome, ChecksumWalk::Outcome::failed);
}

// A fuzzed checkpoint whose corrupt global heap makes HDF5 1.10 loop for
// ever under H5Aread: the walk is stopped at its time limit.
TEST(ChecksumWalk, AFileOnWhichHdf5LoopsIsStoppedInTime) {
  const std::string path =
      std::string(QUICKSAND_SOURCE_DIR) + "/fuzz/regressions/checkpoint/global_heap_loop_in_hdf5.h5";
  const auto t0 = std::chrono::steady_clock::now();
  const ChecksumWalk walk = walk_in_child(path, 2.0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (walk.outcome != ChecksumWalk::Outcome::hung)
    GTEST_SKIP() << "this HDF5 does not loop on the file (fixed upstream?): outcome "
                 << static_cast<int>(walk.outcome) << " " << walk.message;
  EXPECT_LT(seconds, 10.0);
  try {
    require_walk_ends(path, 2.0);
    ADD_FAILURE() << "not refused";
  } catch (const CheckpointRefused& e) {
    EXPECT_EQ(e.kind, CheckpointRefused::Kind::unusable);
    EXPECT_NE(std::string(e.what()).find("did not end within 2 s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qs::test
