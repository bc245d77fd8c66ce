// The first and the last line of every `dem run` and `dem prepare` log on
// stderr: what runs (the command, its files, the particles, the threads, the
// loading) and how long it took with what it made. Both come however short
// the job is (progress lines, progress.hpp, come at most every 30 s in a log
// file). Under --quiet neither: the engine then prints only errors, warnings
// and why a checkpoint is not resumed or a run stopped by a signal.
#pragma once
#include <chrono>
#include <cstddef>
#include <string>
#include <utility>

namespace qs {

class Control;
class System;
struct PrepareConfig;
struct PrepareResult;
struct RunConfig;
struct RunOptions;
struct Series;

class JobLog {
 public:
  using Clock = std::chrono::steady_clock;
  // `command`: "dem run" or "dem prepare"; the wall time counts from `started`.
  JobLog(std::string command, bool quiet, Clock::time_point started = Clock::now())
      : command_(std::move(command)), quiet_(quiet), started_(started) {}
  // "dem run: <what>"
  void start(const std::string& what) const;
  // "dem run: done in 12.3 s wall: <outcome>"
  void done(const std::string& outcome) const;
  double elapsed_seconds() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

 private:
  std::string command_;
  bool quiet_;
  Clock::time_point started_;
};

// What a run's first line says (`resumed`: it continues its checkpoint).
std::string describe_run(const RunOptions& options, const RunConfig& config, const System& system,
                         const Control& control, int threads, bool resumed);
// What its last line says: steps, rows, snapshots, the strain reached, the output.
std::string describe_run_end(const RunOptions& options, const System& system, const Series& series,
                             std::size_t snapshots);
// A preparation's first line, and its last: trials, steps, what the sample reached.
std::string describe_prepare(const std::string& config_path, const std::string& output_path,
                             const PrepareConfig& config, int threads);
std::string describe_prepare_end(const std::string& output_path, const PrepareResult& result);

}  // namespace qs
