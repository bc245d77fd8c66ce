#include "quicksand/files/checkpoint.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/checkpoint_group.hpp"
#include "quicksand/io/checksum.hpp"
#include "quicksand/io/hdf5.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/version.hpp"

namespace qs {

namespace {

using Kind = CheckpointRefused::Kind;

[[noreturn]] void refuse(Kind kind, const std::string& why) { throw CheckpointRefused(kind, why); }

// The reader's messages begin with "sample: " (it reads samples too); here
// they are about a checkpoint.
std::string without_prefix(std::string msg) {
  for (const char* prefix : {"sample: ", "hdf5: "})
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(std::string(prefix).size());
  return msg;
}

}  // namespace

void require_walk_ends(const std::string& path, double seconds) {
  const ChecksumWalk walk = walk_in_child(path, seconds);
  if (walk.outcome == ChecksumWalk::Outcome::hung)
    refuse(Kind::unusable, "reading it did not end within " + std::to_string(static_cast<long>(seconds)) +
                               " s (HDF5 can loop on a damaged file)");
  if (walk.outcome == ChecksumWalk::Outcome::crashed)
    refuse(Kind::unusable, "reading it crashed HDF5 (" + walk.message + ": a damaged file)");
}

std::string checkpoint_path(const std::string& output) { return output + ".checkpoint"; }

std::vector<unsigned char> run_file_bytes(const RunFile& f, const RunProgress* progress, const Control* control) {
  h5::MemoryFile file;
  {
    h5::write_attr(file, "config", f.config.text);
    h5::write_attr(file, "engine_version", std::string(engine_version()));
    h5::write_attr(file, "engine_build", engine_build());
    h5::write_attr(file, "format", kCheckpointFormat);
    h5::write_attr(file, "threads", static_cast<std::int64_t>(f.threads));
    h5::write_attr(file, "wall_seconds", f.wall_seconds);
    {
      h5::Handle g = h5::create_group(file, "series");
      f.series.write(g);
    }
    {
      h5::Handle g = h5::create_group(file, "final");
      write_state(g, f.system, f.config.text);
    }
    if (!f.snapshots.empty()) {
      h5::Handle g = h5::create_group(file, "snapshots");
      for (std::size_t k = 0; k < f.snapshots.size(); ++k) write_snapshot(g, snapshot_name(k), f.snapshots[k]);
    }
    if (progress && control) {
      h5::Handle g = h5::create_group(file, "resume");
      h5::write_mat3(g, "h_reference", progress->h_reference, "m");
      h5::write_attr(g, "next_output", progress->next_output);
      h5::write_attr(g, "sample_digest", static_cast<std::int64_t>(progress->sample_digest));
      // The step size in force (an adaptive one changes during a run), the
      // step and the time: a resumed run continues with exactly these.
      h5::write_attr(g, "dt", f.system.dt);
      h5::write_attr(g, "step", static_cast<std::int64_t>(f.system.step));
      h5::write_attr(g, "time", f.system.time);
      h5::Handle c = h5::create_group(g, "control");
      CheckpointGroup control_state(c.id());
      control->save(control_state);
    }
  }
  return sealed_bytes(file);
}

void write_run_file(const std::string& path, const RunFile& file) { write_file_atomically(path, run_file_bytes(file)); }

void write_checkpoint(const std::string& path, const RunFile& file, const RunProgress& progress,
                      const Control& control) {
  write_file_atomically(path, run_file_bytes(file, &progress, &control));
}

ResumedRun read_checkpoint(const std::string& path, const RunConfig& cfg, const std::optional<SampleIdentity>& sample,
                           Stepper& stepper, const CheckpointReadOptions& options) {
  ResumedRun r;
  try {
    h5::Handle file = h5::open_file(path);
    if (options.verify_checksum && verify_checksum(file) == ChecksumStatus::absent)
      refuse(Kind::unusable, "it has no checksum (written by an engine before checksums, or not by dem)");
    const std::string version =
        h5::has_attr(file, "engine_version") ? h5::read_attr_string(file, "engine_version") : "unknown";
    if (!h5::has_attr(file, "format") || !h5::exists(file, "resume"))
      refuse(Kind::unusable, "it was written by an older engine (" + version + ") in another format");
    const std::int64_t format = h5::read_attr_int(file, "format");
    if (format != kCheckpointFormat)
      refuse(Kind::unusable, "it is in checkpoint format " + std::to_string(format) + " (engine " + version +
                                 "); this engine (" + engine_version() + ") reads format " +
                                 std::to_string(kCheckpointFormat));
    if (version != engine_version())
      r.note = "written by engine " + version + ", this is " + engine_version() + "; the checkpoint format (" +
               std::to_string(format) + ") is the same: resuming it";
    if (h5::read_attr_string(file, "config") != cfg.text) refuse(Kind::other_run, "it was written with a different config");
    h5::Handle rg = h5::open_group(file, "resume");
    r.progress.sample_digest = static_cast<std::uint64_t>(h5::read_attr_int(rg, "sample_digest"));
    if (sample && r.progress.sample_digest != sample->digest)
      refuse(Kind::other_run, "it was written from another sample than " + sample->path);

    r.system = load_sample(path, cfg.engine, stepper, /*verify_checksum=*/false);  // (verified above)
    System& sys = r.system;
    const double dt = h5::read_attr_double(rg, "dt");
    const std::int64_t step = h5::read_attr_int(rg, "step");
    const double time = h5::read_attr_double(rg, "time");
    if (!(std::isfinite(dt) && dt > 0)) refuse(Kind::unusable, "its /resume dt is not finite and > 0");
    if (step < 0) refuse(Kind::unusable, "its /resume step is negative");
    if (!(std::isfinite(time) && time >= 0)) refuse(Kind::unusable, "its /resume time is not finite and >= 0");
    sys.dt = dt;
    sys.step = static_cast<std::uint64_t>(step);
    sys.time = time;
    {
      h5::Handle sg = h5::open_group(file, "series");
      r.series.read(sg);
    }
    if (h5::exists(file, "snapshots")) {
      h5::Handle snaps = h5::open_group(file, "snapshots");
      for (std::size_t k = 0;; ++k) {
        const std::string name = snapshot_name(k);
        if (!h5::exists(snaps, name)) break;
        h5::Handle g = h5::open_group(snaps, name);
        r.snapshots.push_back(read_snapshot(g));
      }
    }
    r.progress.h_reference = h5::read_mat3(rg, "h_reference");
    r.progress.next_output = h5::read_attr_double(rg, "next_output");
    r.progress.wall_seconds = h5::read_attr_double(file, "wall_seconds");
    try {
      (void)Cell(r.progress.h_reference);
    } catch (const Error& e) {
      refuse(Kind::unusable, std::string("its /resume/h_reference: ") + e.what());
    }
    // The loading from the run's first cell, then its own state.
    r.control = cfg.control.make(LoadingStart{sys, r.progress.h_reference, 0});
    h5::Handle cg = h5::open_group(rg, "control");
    r.control->restore(CheckpointGroup(cg.id()));
  } catch (const CheckpointRefused&) {
    throw;
  } catch (const Error& e) {
    std::string msg = without_prefix(e.what());
    if (msg.rfind(path + ": ", 0) == 0) msg = without_prefix(msg.substr(path.size() + 2));
    refuse(Kind::unusable, msg);
  }
  return r;
}

std::optional<ResumedRun> resume_from_checkpoint(const std::string& path, const RunConfig& cfg,
                                                 const std::optional<SampleIdentity>& sample, Stepper& stepper,
                                                 RefusedCheckpoint on_refused) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  try {
    require_walk_ends(path, walk_time_limit(path));
    ResumedRun resumed = read_checkpoint(path, cfg, sample, stepper);
    if (!resumed.note.empty()) std::fprintf(stderr, "dem run: checkpoint %s: %s\n", path.c_str(), resumed.note.c_str());
    return resumed;
  } catch (const CheckpointRefused& e) {
    if (on_refused == RefusedCheckpoint::fail || !sample)
      throw Error("resume: checkpoint " + path + " cannot be resumed: " + e.what() +
                  "; delete it, or use --restart to start the run over from the sample");
    std::fprintf(stderr, "dem run: checkpoint %s cannot be resumed: %s; starting from the sample\n", path.c_str(),
                 e.what());
    return std::nullopt;
  }
}

}  // namespace qs
