// Outputs reach the disk whole or not at all: a write that fails (here a
// file-size limit, which makes write() fail as a full disk does) leaves the
// final name as it was, no temporary, and an error naming the file and the
// cause; an output is never one of the inputs, nor anything but a regular
// file. (Temporaries of killed processes: output_lock_test.cpp. The
// full-disk case itself, on a small tmpfs, is tests/python/test_full_disk.py.)
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/hdf5.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<unsigned char> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

std::vector<std::string> listing(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Writes under a file-size limit of `limit` bytes (write() then fails with
// EFBIG, as with ENOSPC on a full disk: partway through the file).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t limit) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit l = saved_;
    l.rlim_cur = limit;
    setrlimit(RLIMIT_FSIZE, &l);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(AtomicFile, WritesTheWholeFileAndLeavesNoTemporary) {
  TempDir dir("atomic_ok");
  const std::string path = dir.file("out.bin");
  write_file_atomically(path, bytes_of("first"));
  write_file_atomically(path, bytes_of("second version"));
  EXPECT_EQ(read_file(path), "second version");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"out.bin"});
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNamesTheCause) {
  TempDir dir("atomic_fail");
  const std::string path = dir.file("out.bin");
  write_file_atomically(path, bytes_of("the old file"));
  const std::vector<unsigned char> big(1 << 20, 'x');
  for (rlim_t limit : {rlim_t(0), rlim_t(4096), rlim_t((1 << 20) - 1)}) {
    std::string message;
    {
      FileSizeLimit cap(limit);
      try {
        write_file_atomically(path, big);
      } catch (const Error& e) {
        message = e.what();
      }
    }
    EXPECT_NE(message.find("cannot write " + path), std::string::npos) << message;
    EXPECT_NE(message.find("File too large"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_EQ(read_file(path), "the old file") << "limit " << limit;
    EXPECT_EQ(listing(dir), std::vector<std::string>{"out.bin"}) << "limit " << limit;
  }
}

TEST(AtomicFile, AFailedFirstWriteLeavesNoFile) {
  TempDir dir("atomic_none");
  const std::string path = dir.file("out.bin");
  {
    FileSizeLimit cap(100);
    EXPECT_THROW(write_file_atomically(path, std::vector<unsigned char>(1000, 'y')), Error);
  }
  EXPECT_TRUE(listing(dir).empty());
  EXPECT_THROW(write_file_atomically(dir.file("no/such/dir/out.bin"), bytes_of("x")), Error);
  EXPECT_THROW(check_output_directory(dir.file("no/such/out.bin")), Error);
  EXPECT_NO_THROW(check_output_directory(dir.file("out.bin")));
}

TEST(AtomicFile, AnOutputIsNeverAnInput) {
  TempDir dir("atomic_same");
  const std::string input = dir.file("sample.h5");
  write_file_atomically(input, bytes_of("a sample"));
  fs::create_symlink(input, dir.file("link.h5"));
  fs::create_hard_link(input, dir.file("hard.h5"));
  for (const std::string& out : {input, dir.file("link.h5"), dir.file("hard.h5"), dir.file("./sample.h5")}) {
    try {
      require_not_an_input(out, input, "the sample");
      ADD_FAILURE() << out << " was taken as an output";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is the sample"), std::string::npos) << e.what();
    }
  }
  write_file_atomically(dir.file("other.h5"), bytes_of("a sample"));  // same bytes, another file
  EXPECT_NO_THROW(require_not_an_input(dir.file("other.h5"), input, "the sample"));
  EXPECT_NO_THROW(require_not_an_input(dir.file("new.h5"), input, "the sample"));
}

TEST(MemoryFile, ItsImageIsAReadableHdf5File) {
  TempDir dir("memory_file");
  const std::string path = dir.file("m.h5");
  {
    h5::MemoryFile file;
    const double values[3] = {1.5, -2.0, 3.25};
    h5::Handle g = h5::create_group(file, "series");
    h5::write_doubles(g, "x", values, {3});
    h5::write_attr(file, "config", std::string("{}"));
    EXPECT_TRUE(listing(dir).empty());  // nothing on disk yet
    write_file_atomically(path, file.bytes());
  }
  h5::Handle f = h5::open_file(path);
  h5::Handle g = h5::open_group(f, "series");
  EXPECT_EQ(h5::read_doubles(g, "x", {3}), (std::vector<double>{1.5, -2.0, 3.25}));
  EXPECT_EQ(h5::read_attr_string(f, "config"), "{}");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"m.h5"});
}

}  // namespace
}  // namespace qs::test
