// One writer per output. A command that writes OUT (and OUT.checkpoint)
// holds an advisory lock (flock) on the file OUT.lock beside it for its whole
// run; the file names the holder ("pid 1234 host node07"). A second command
// on the same output is refused with a line naming the holder. The lock is
// released when the process ends, however it ends (a SIGKILL included); a
// lock file left by a killed process holds no lock and is simply taken over.
// Creating the lock file is also the check that the output's directory is
// writable, before any work.
//
// Holding the lock is what proves temporaries of OUT (OUT.tmp.PID) dead: no
// other dem writes OUT meanwhile, on this host or another one sharing the
// file system (where a pid means nothing), so leftovers are removed; never a
// file that is one of the command's inputs.
#pragma once
#include <string>
#include <vector>

namespace qs {

class OutputLock {
 public:
  // Throws Error (one line) when the lock file cannot be created (the
  // directory is not writable) or another process holds the lock.
  explicit OutputLock(const std::string& output);
  ~OutputLock();  // removes the lock file, then releases the lock
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  // Removes NAME.tmp.DIGITS beside `name` (an output this lock covers) when
  // it is a regular file that is empty or an HDF5 file (what dem's
  // temporaries hold) and is none of `inputs` (same device and inode).
  void remove_stale_temporaries(const std::string& name, const std::vector<std::string>& inputs) const;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// The lock file of an output.
std::string lock_path(const std::string& output);

}  // namespace qs
