#include "quicksand/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "quicksand/types.hpp"

namespace qs {

namespace {

namespace fs = std::filesystem;

const std::string kTempMarker = ".tmp.";

std::string temp_name(const std::string& final_path) {
  return final_path + kTempMarker + std::to_string(::getpid());
}

std::string directory_of(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

[[noreturn]] void fail(const std::string& final_path, const std::string& temp, int error) {
  if (!temp.empty()) ::unlink(temp.c_str());
  throw Error("output: cannot write " + final_path + ": " + std::strerror(error));
}

// The temporary written in full and on the device, or an exception.
void write_temporary(const std::string& final_path, const std::string& temp,
                     const std::vector<unsigned char>& bytes) {
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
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

void write_file_atomically(const std::string& final_path, const std::vector<unsigned char>& bytes) {
  const std::string temp = temp_name(final_path);
  write_temporary(final_path, temp, bytes);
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

void remove_stale_temporaries(const std::string& final_path) {
  const fs::path final(final_path);
  const std::string prefix = final.filename().string() + kTempMarker;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(directory_of(final_path), ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(pid_text);
    // (A process that still runs, or one this user cannot signal, is left alone.)
    if (pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
}

void require_not_an_input(const std::string& output, const std::string& input, const std::string& what) {
  struct stat out {}, in {};
  if (::stat(output.c_str(), &out) != 0 || ::stat(input.c_str(), &in) != 0) return;  // (no file: not the same)
  if (out.st_dev == in.st_dev && out.st_ino == in.st_ino)
    throw Error("output: " + output + " is " + what + " " + input +
                " (the same file); writing it would destroy the input, choose another output");
}

}  // namespace qs
