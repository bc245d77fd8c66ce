#include "quicksand/io/checksum_walk.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "quicksand/io/checksum.hpp"
#include "quicksand/io/hdf5.hpp"

namespace qs {

ChecksumWalk walk_in_child(const std::string& path, double seconds, void (*in_child)()) {
  int fds[2];
  if (::pipe(fds) != 0) return {ChecksumWalk::Outcome::failed, std::string("cannot make a pipe: ") + std::strerror(errno)};
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return {ChecksumWalk::Outcome::failed, std::string("cannot fork: ") + std::strerror(errno)};
  }
  if (child == 0) {  // (no threads here: HDF5 and the hash only; _exit, nothing flushed twice)
    ::close(fds[0]);
    // A child looping in HDF5 must not outlive its time, nor its parent
    // (one ended by a signal meanwhile).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::alarm(static_cast<unsigned>(seconds) + 2);
    if (in_child) in_child();
    char code = 'f';
    std::string msg;
    try {
      h5::Handle file = h5::open_file(path);
      const std::string actual = file_checksum(file);
      if (!h5::has_attr(file, kChecksumAttribute)) {
        code = 'a';
      } else {
        const std::string stored = h5::read_attr_string(file, kChecksumAttribute);
        code = stored == actual ? 'v' : 'm';
      }
    } catch (const std::exception& e) {
      msg = e.what();
    }
    std::string out = std::string(1, code) + msg;
    for (std::size_t done = 0; done < out.size();) {
      const ssize_t n = ::write(fds[1], out.data() + done, out.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  bool hung = false;
  while (true) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      hung = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min(left * 1000.0, 1000.0)) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // (the child closed the pipe: done)
    answer.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (hung) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (hung) return {ChecksumWalk::Outcome::hung, ""};
  if (answer.empty())
    return {ChecksumWalk::Outcome::crashed,
            WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                : "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1)};
  const std::string msg = answer.substr(1);
  switch (answer[0]) {
    case 'v': return {ChecksumWalk::Outcome::verified, ""};
    case 'a': return {ChecksumWalk::Outcome::absent, ""};
    case 'm': return {ChecksumWalk::Outcome::mismatch, msg};
    default: return {ChecksumWalk::Outcome::failed, msg};
  }
}

double walk_time_limit(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  return 30.0 + (ec ? 0.0 : static_cast<double>(bytes) / 20e6);
}

}  // namespace qs
