// One writer per output (io/output_lock.hpp): a second lock on the same
// output is refused naming the holder's pid and host, the lock file goes
// with its holder, a lock file left by a killed process is taken over, and
// under the lock the output's dead temporaries are removed, but never an
// input, a file that is not dem's, or anything but a regular file. Outputs
// and inputs that are not regular files are refused (io/atomic_file.hpp).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <fstream>

#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/output_lock.hpp"
#include "quicksand/types.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

namespace fs = std::filesystem;

std::vector<unsigned char> hdf5_bytes() { return {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n', 0, 0}; }

void write_bytes(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string host() {
  char name[HOST_NAME_MAX + 1] = {};
  gethostname(name, sizeof(name) - 1);
  return name;
}

TEST(OutputLock, ASecondWriterIsRefusedNamingTheHolder) {
  TempDir dir("lock_second");
  const std::string out = dir.file("out.h5");
  {
    const OutputLock first(out);
    EXPECT_TRUE(fs::exists(out + ".lock"));
    // (flock locks belong to an open file: a second open conflicts in this process too.)
    const std::string msg = error_of([&] { OutputLock second(out); });
    EXPECT_NE(msg.find("is being written by another dem run"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pid " + std::to_string(getpid())), std::string::npos) << msg;
    EXPECT_NE(msg.find("host " + host()), std::string::npos) << msg;
    EXPECT_NE(msg.find(out + ".lock"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    EXPECT_NO_THROW(OutputLock other(dir.file("other.h5")));  // another output
  }
  EXPECT_FALSE(fs::exists(out + ".lock")) << "the lock file goes with its holder";
  EXPECT_NO_THROW(OutputLock again(out));
}

TEST(OutputLock, ALockFileLeftByAKilledProcessIsTakenOver) {
  TempDir dir("lock_stale");
  const std::string out = dir.file("out.h5");
  std::ofstream(out + ".lock") << "pid 999999 host elsewhere\n";  // nobody holds it
  EXPECT_NO_THROW(OutputLock lock(out));
}

TEST(OutputLock, TheLockFileMustBeARegularFile) {
  TempDir dir("lock_link");
  const std::string out = dir.file("out.h5");
  fs::create_symlink(dir.file("elsewhere"), out + ".lock");
  const std::string msg = error_of([&] { OutputLock lock(out); });
  EXPECT_NE(msg.find("symbolic link"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir.file("elsewhere"))) << "the link was followed";
}

// As root, permission bits do not stop writes (the Python tests check a
// read-only file system for that case): the check then runs in a child
// that gives up root for nobody's uid.
TEST(OutputLock, AnUnwritableDirectoryIsFoundBeforeAnyWork) {
  TempDir dir("lock_readonly");
  const std::string sub = dir.file("ro");
  fs::create_directory(sub);
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::others_exec | fs::perms::group_exec);
  fs::permissions(sub, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::others_read |
                           fs::perms::others_exec);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(2);
    const std::string msg = error_of([&] { OutputLock lock(sub + "/out.h5"); });
    (void)!write(fds[1], msg.data(), msg.size());
    _exit(0);
  }
  close(fds[1]);
  std::string msg;
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) msg.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  fs::permissions(sub, fs::perms::owner_all);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "could not drop root";
  EXPECT_NE(msg.find("cannot write in " + sub), std::string::npos) << msg;
  EXPECT_NE(msg.find("Permission denied"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(sub + "/out.h5.lock"));
}

TEST(OutputLock, UnderTheLockDeadTemporariesGoButNeverAnInput) {
  TempDir dir("lock_stale_temps");
  const std::string out = dir.file("out.h5"), checkpoint = out + ".checkpoint";
  // (The pid of a live process too: under the lock no dem writes this
  // output, and on a shared file system a pid names nothing.)
  const std::string dead = out + ".tmp.999998", live = out + ".tmp." + std::to_string(getppid()),
                    empty = checkpoint + ".tmp.12", input = out + ".tmp.999997",
                    not_ours = out + ".tmp.77", other = dir.file("other.h5.tmp.5"),
                    not_a_pid = out + ".tmp.x5", link = out + ".tmp.6";
  for (const std::string& f : {dead, live, input, other, not_a_pid}) write_bytes(f, hdf5_bytes());
  write_bytes(empty, {});
  std::ofstream(not_ours) << "someone's notes";
  fs::create_symlink(input, link);
  const OutputLock lock(out);
  lock.remove_stale_temporaries(out, {dir.file("run.json"), input});
  lock.remove_stale_temporaries(checkpoint, {dir.file("run.json"), input});
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(live));
  EXPECT_FALSE(fs::exists(empty));
  EXPECT_TRUE(fs::exists(input)) << "an input is never removed";
  EXPECT_TRUE(fs::exists(not_ours)) << "not an HDF5 file: not a temporary of dem";
  EXPECT_TRUE(fs::exists(other)) << "another output's";
  EXPECT_TRUE(fs::exists(not_a_pid));
  EXPECT_TRUE(fs::is_symlink(link)) << "only regular files";
}

TEST(OutputPaths, OnlyRegularFilesAreReplaced) {
  TempDir dir("outputs");
  const std::string regular = dir.file("r.h5"), link = dir.file("l.h5"), fifo = dir.file("f.h5"),
                    directory = dir.file("d.h5");
  write_bytes(regular, hdf5_bytes());
  fs::create_symlink(regular, link);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  fs::create_directory(directory);
  EXPECT_NO_THROW(require_replaceable_output(regular));
  EXPECT_NO_THROW(require_replaceable_output(dir.file("new.h5")));
  EXPECT_NE(error_of([&] { require_replaceable_output(link); }).find("is a symbolic link to " + regular),
            std::string::npos);
  EXPECT_NE(error_of([&] { require_replaceable_output(fifo); }).find("is a FIFO"), std::string::npos);
  EXPECT_NE(error_of([&] { require_replaceable_output(directory); }).find("is a directory"), std::string::npos);
  // The rename is checked too: a FIFO that appeared meanwhile is left as it is.
  EXPECT_NE(error_of([&] { write_file_atomically(fifo, hdf5_bytes()); }).find("not a regular file"),
            std::string::npos);
  struct stat st {};
  ASSERT_EQ(lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_FALSE(fs::exists(fifo + ".tmp." + std::to_string(getpid())));
  // Inputs: a link to a regular file is fine, a FIFO is refused before it is opened.
  EXPECT_NO_THROW(require_regular_input(link, "sample"));
  EXPECT_NE(error_of([&] { require_regular_input(fifo, "sample"); }).find("sample: " + fifo + " is a FIFO"),
            std::string::npos);
}

TEST(OutputPaths, ACharacterDeviceIsNotReplaced) {
  if (geteuid() != 0) GTEST_SKIP() << "mknod of a character device needs root (CI runs as root)";
  TempDir dir("outputs_device");
  const std::string null = dir.file("null.h5");
  ASSERT_EQ(mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  EXPECT_NE(error_of([&] { require_replaceable_output(null); }).find("is a character device"), std::string::npos);
  EXPECT_NE(error_of([&] { write_file_atomically(null, hdf5_bytes()); }).find("not a regular file"),
            std::string::npos);
  struct stat st {};
  ASSERT_EQ(lstat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
}

}  // namespace
}  // namespace qs::test
