#include "quicksand/io/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>

#include "quicksand/types.hpp"

namespace qs {

namespace {

namespace fs = std::filesystem;

std::string this_host() {
  char name[HOST_NAME_MAX + 1] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "unknown";
  return name;
}

// "pid 1234 on host node07" from a lock file's text, or what is known.
std::string holder_of(int fd) {
  char text[512] = {};
  const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
  std::string s = n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
  long pid = 0;
  char host[256] = {};
  if (std::sscanf(s.c_str(), "pid %ld host %255s", &pid, host) == 2)
    return "pid " + std::to_string(pid) + " on host " + host;
  return "a process that has not yet written its pid and host";
}

bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

// What dem's temporaries hold: nothing yet, or the start of an HDF5 file.
bool looks_like_ours(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  unsigned char head[8] = {};
  const ssize_t n = ::read(fd, head, sizeof(head));
  ::close(fd);
  static const unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  return n == 0 || (n == 8 && std::memcmp(head, kHdf5, 8) == 0);
}

}  // namespace

std::string lock_path(const std::string& output) { return output + ".lock"; }

OutputLock::OutputLock(const std::string& output) : path_(lock_path(output)) {
  const std::string dir = fs::path(output).parent_path().empty() ? "." : fs::path(output).parent_path().string();
  // A holder that ends between our open and our lock has removed the name
  // we opened: then open again (at most a few times: each is a new holder).
  for (int attempt = 0; attempt < 16; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == ELOOP)
        throw Error("output: the lock file " + path_ + " is a symbolic link; remove it (dem makes its own)");
      throw Error("output: cannot write in " + dir + ": " + std::strerror(errno) + " (creating the lock file " +
                  path_ + " for " + output + ")");
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw Error("output: the lock file " + path_ + " is not a regular file; remove it (dem makes its own)");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string holder = error == EWOULDBLOCK ? holder_of(fd) : "";
      ::close(fd);
      if (error == EWOULDBLOCK)
        throw Error("output: " + output + " is being written by another dem run (" + holder + "; lock " + path_ +
                    "): wait for it to end, or choose another output");
      throw Error("output: cannot lock " + path_ + ": " + std::strerror(error));
    }
    struct stat now {};
    if (::stat(path_.c_str(), &now) != 0 || !same_file(st, now)) {
      ::close(fd);
      continue;
    }
    fd_ = fd;
    break;
  }
  if (fd_ < 0) throw Error("output: cannot lock " + path_ + ": it keeps being replaced");
  // Who holds it, for the message of a second run. (A full disk may refuse
  // these few bytes; the lock holds all the same.)
  const std::string text = "pid " + std::to_string(::getpid()) + " host " + this_host() + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, text.data(), text.size(), 0);
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  // Removed while still held: a run waiting on this name then finds it gone
  // and makes a new one (the check after its lock).
  struct stat mine {}, now {};
  if (::fstat(fd_, &mine) == 0 && ::stat(path_.c_str(), &now) == 0 && same_file(mine, now)) ::unlink(path_.c_str());
  ::close(fd_);
}

void OutputLock::remove_stale_temporaries(const std::string& name, const std::vector<std::string>& inputs) const {
  const fs::path final(name);
  const std::string prefix = final.filename().string() + ".tmp.";
  const fs::path dir = final.parent_path().empty() ? fs::path(".") : final.parent_path();
  std::vector<struct stat> kept;
  for (const std::string& input : inputs) {
    struct stat st {};
    if (!input.empty() && ::stat(input.c_str(), &st) == 0) kept.push_back(st);
  }
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    if (file.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid_text = file.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    struct stat st {};
    if (::lstat(e.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    bool is_input = false;
    for (const struct stat& in : kept) is_input = is_input || same_file(in, st);
    if (is_input || !looks_like_ours(e.path().string())) continue;
    fs::remove(e.path(), ec);
  }
}

}  // namespace qs
