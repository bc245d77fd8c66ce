#include "quicksand/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "quicksand/types.hpp"

namespace qs {

namespace {

namespace fs = std::filesystem;

std::string directory_of(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

// What a file that is not a regular one is, for messages.
std::string kind_of(mode_t mode) {
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

[[noreturn]] void fail(const std::string& final_path, const std::string& temp, int error) {
  if (!temp.empty()) ::unlink(temp.c_str());
  throw Error("output: cannot write " + final_path + ": " + std::strerror(error));
}

// The temporary written in full and on the device, or an exception. A file
// already under the temporary's name is a dead process's (the caller holds
// the output's lock, io/output_lock.hpp): it is replaced, never followed.
void write_temporary(const std::string& final_path, const std::string& temp,
                     const std::vector<unsigned char>& bytes) {
  ::unlink(temp.c_str());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) fail(final_path, "", errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      fail(final_path, temp, error);
    }
    done += static_cast<std::size_t>(n);
  }
  // A delayed allocation failure (full disk, quota) shows at fsync or close.
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail(final_path, temp, error);
  }
  if (::close(fd) != 0) fail(final_path, temp, errno);
}

}  // namespace

std::string temporary_name(const std::string& final_path) {
  return final_path + ".tmp." + std::to_string(::getpid());
}

void write_file_atomically(const std::string& final_path, const std::vector<unsigned char>& bytes) {
  const std::string temp = temporary_name(final_path);
  write_temporary(final_path, temp, bytes);
  // (Checked again here: the rename would replace whatever the name is now.)
  struct stat st {};
  if (::lstat(final_path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    ::unlink(temp.c_str());
    throw Error("output: cannot write " + final_path + ": it is " + kind_of(st.st_mode) +
                ", not a regular file (left as it is)");
  }
  if (::rename(temp.c_str(), final_path.c_str()) != 0) fail(final_path, temp, errno);
  // The rename itself reaches the device with the directory.
  const int dir = ::open(directory_of(final_path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void check_output_directory(const std::string& final_path) {
  const fs::path dir = fs::path(final_path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir)) throw Error("output: directory " + dir.string() + " does not exist");
}

void require_replaceable_output(const std::string& final_path) {
  struct stat st {};
  if (::lstat(final_path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  if (S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const fs::path target = fs::read_symlink(final_path, ec);
    throw Error("output: " + final_path + " is a symbolic link" + (ec ? "" : " to " + target.string()) +
                "; dem does not write through links: give the target's path, or remove the link");
  }
  throw Error("output: " + final_path + " is " + kind_of(st.st_mode) +
              ", not a regular file; dem replaces only regular files: choose another output");
}

void require_regular_input(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw Error(what + ": " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw Error(what + ": " + path + " is " + kind_of(st.st_mode) + ", not a regular file (give a file's path)");
}

void require_room(const std::string& final_path, std::size_t bytes, const std::string& what) {
  struct statvfs vfs {};
  if (::statvfs(directory_of(final_path).c_str(), &vfs) != 0 || vfs.f_blocks == 0) return;
  const unsigned long long free = static_cast<unsigned long long>(vfs.f_bavail) * vfs.f_frsize;
  if (free < bytes)
    throw Error("output: no room for " + final_path + ": " + directory_of(final_path) + " has " +
                std::to_string(free) + " bytes free, " + what + " needs about " + std::to_string(bytes) +
                " (No space left on device)");
}

void require_not_an_input(const std::string& output, const std::string& input, const std::string& what) {
  struct stat out {}, in {};
  if (::stat(output.c_str(), &out) != 0 || ::stat(input.c_str(), &in) != 0) return;  // (no file: not the same)
  if (out.st_dev == in.st_dev && out.st_ino == in.st_ino)
    throw Error("output: " + output + " is " + what + " " + input +
                " (the same file); writing it would destroy the input, choose another output");
}

}  // namespace qs
