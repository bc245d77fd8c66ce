// Run files and checkpoints: writing and reading back everything a run needs
// to continue exactly (layout: docs/file_formats.md, "Run file").
//
// A checkpoint (OUT.checkpoint) is a run file with a /resume group: where
// strains are measured from, the output schedule, the step, time and time
// step (dt) it stopped at, the loading's own state and a digest of the
// sample the run started from. Every file carries the checksum of
// io/checksum.hpp and the engine version that wrote it; a checkpoint also
// its format number (kCheckpointFormat). Reading one verifies all of them
// before any of it is used.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quicksand/control/control.hpp"
#include "quicksand/io/checksum_walk.hpp"
#include "quicksand/config/run_config.hpp"
#include "quicksand/files/series.hpp"
#include "quicksand/files/snapshot.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"

namespace qs {

// The layout of /resume and what it means. Raised when either changes: a
// checkpoint of another format is refused, one of another engine version
// in this format is resumed (with a note).
inline constexpr std::int64_t kCheckpointFormat = 2;

std::string checkpoint_path(const std::string& output);  // OUTPUT.checkpoint

// What a run needs besides the system and its control to continue exactly.
struct RunProgress {
  Mat3 h_reference = Mat3::Identity();  // strains are measured from here
  double next_output = 0.0;             // the output schedule's next strain
  double wall_seconds = 0.0;            // of the run so far
  std::uint64_t sample_digest = 0;      // of the state the run started from
};

// What a run file holds.
struct RunFile {
  const System& system;
  const Series& series;
  const std::vector<Snapshot>& snapshots;
  const RunConfig& config;
  int threads;
  double wall_seconds;
};

// The finished file (sealed with its checksum): a run's output, or with
// `progress` and `control` a checkpoint.
std::vector<unsigned char> run_file_bytes(const RunFile& file, const RunProgress* progress = nullptr,
                                          const Control* control = nullptr);
void write_run_file(const std::string& path, const RunFile& file);
void write_checkpoint(const std::string& path, const RunFile& file, const RunProgress& progress,
                      const Control& control);

// Why a checkpoint is not resumed.
struct CheckpointRefused : Error {
  enum class Kind {
    other_run,  // whole, but of another config or sample
    unusable,   // truncated, damaged or edited (checksum), older, or another format
  };
  CheckpointRefused(Kind k, const std::string& why) : Error(why), kind(k) {}
  Kind kind;
};

struct ResumedRun {
  System system;
  Series series;
  std::vector<Snapshot> snapshots;
  RunProgress progress;
  std::unique_ptr<Control> control;
  std::string note;  // for stderr: resumed from another engine version, same format
};

struct CheckpointReadOptions {
  // A fuzzer turns it off to reach the reader behind the checksum (a file
  // edited on purpose can carry a correct one).
  bool verify_checksum = true;
};

// Throws CheckpointRefused (unusable) when the walk hangs or crashes; any
// other outcome is left to read_checkpoint to report.
void require_walk_ends(const std::string& path, double seconds);

// The sample a run is given, by the digest of its state (state_digest).
struct SampleIdentity {
  std::string path;
  std::uint64_t digest = 0;
};

// The checkpoint at `path` of the run of `config` (from `sample`, when
// given: the checkpoint's starting state must be it), loaded with the run's
// engine settings (its forces evaluated by `stepper`), its control restored,
// dt, step and time as stored.
// Throws CheckpointRefused saying why (one line, without the path).
ResumedRun read_checkpoint(const std::string& path, const RunConfig& config, const std::optional<SampleIdentity>& sample,
                           Stepper& stepper, const CheckpointReadOptions& options = {});

// What a run does with a checkpoint it is not given to resume.
enum class RefusedCheckpoint {
  fail,                    // --resume: an error saying how to go on
  start_from_sample,       // --resume-if-matching: say why on stderr and start over (when there is a sample)
};

// The run's checkpoint at `path` to continue from, or none when there is no
// file: first walked (require_walk_ends), then read (read_checkpoint), its
// note on stderr. A refused one throws Error, or with `start_from_sample`
// and a sample gives none after saying why on stderr.
std::optional<ResumedRun> resume_from_checkpoint(const std::string& path, const RunConfig& config,
                                                 const std::optional<SampleIdentity>& sample, Stepper& stepper,
                                                 RefusedCheckpoint on_refused);

}  // namespace qs
