// The dem command line on bad input: non-zero exit, a one-line error on
// stderr that names the problem, and no output file (nor temporary file)
// left behind. A valid run is checked first so the failures are for the
// stated reasons.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/io/output_lock.hpp"
#include "test_helpers.hpp"

namespace qs::test {
namespace {

struct Result {
  int exit_code = -1;
  std::string err;
};

// `env dem args`, with `redirect` sending its output into `file`: the exit
// code and what the file got (the file is removed).
std::pair<int, std::string> run_into(const std::string& env, const std::string& args, const std::string& redirect,
                                     const std::string& file) {
  const std::string cmd = env + " '" + QUICKSAND_DEM_BINARY + "' " + args + " " + redirect;
  const int status = std::system(cmd.c_str());
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::filesystem::remove(file);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

Result run_dem(const std::string& args, const TempDir& dir) {
  const std::string err_file = dir.file("stderr.txt");
  const auto [exit_code, err] = run_into("", args, "> /dev/null 2> '" + err_file + "'", err_file);
  return {exit_code, err};
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A minimal sample: a cubic cell with a few far-apart spheres.
void write_sample(const std::string& path, const std::vector<double>& radii) {
  const double side = 20 * 0.3e-3;
  h5::Handle f = h5::create_file(path);
  {
    h5::Handle g = h5::create_group(f, "cell");
    h5::write_mat3(g, "h", side * Mat3::Identity());
  }
  h5::Handle g = h5::create_group(f, "particles");
  std::vector<Vec3> x;
  for (std::size_t i = 0; i < radii.size(); ++i) x.push_back(side * Vec3(0.1 + 0.2 * i, 0.5, 0.3 + 0.1 * i));
  h5::write_vec3s(g, "position", x);
  h5::write_doubles(g, "radius", radii.data(), {radii.size()});
}

const char* kValidRun = R"({ "material": { "friction": 0.5 }, "control": { "type": "none" },
  "stop": { "steps": 20 }, "output": { "every_steps": 10 } })";

std::set<std::string> listing(const TempDir& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) names.insert(e.path().filename().string());
  return names;
}

// Runs `dem run` and checks the failure contract; `needle` must appear in the message.
void expect_clean_failure(const TempDir& dir, const std::string& args, const std::string& output,
                          const std::string& needle) {
  const auto before = listing(dir);
  const Result r = run_dem(args, dir);
  EXPECT_NE(r.exit_code, 0) << args;
  ASSERT_FALSE(r.err.empty()) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "message does not mention '" << needle << "': " << r.err;
  EXPECT_FALSE(std::filesystem::exists(output)) << "output file left behind for: " << args;
  EXPECT_EQ(listing(dir), before) << "files created (temporaries?) for: " << args << " / " << r.err;
}

class Cli : public ::testing::Test {
 protected:
  TempDir dir{"cli"};
  std::string sample = dir.file("sample.h5");
  std::string config = dir.file("run.json");
  std::string out = dir.file("out.h5");
  void SetUp() override {
    write_sample(sample, {0.15e-3, 0.14e-3, 0.16e-3});
    write_text(config, kValidRun);
  }
  std::string run_args(const std::string& cfg, const std::string& smp) const {
    return "run '" + cfg + "' --sample '" + smp + "' -o '" + out + "' --quiet";
  }
};

TEST_F(Cli, ValidRunSucceeds) {
  const Result r = run_dem(run_args(config, sample), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));
  h5::Handle f = h5::open_file(out);
  EXPECT_TRUE(h5::exists(f, "series/p"));
  EXPECT_TRUE(h5::exists(f, "final/particles/radius"));
}

TEST_F(Cli, BenchRejectsAnUnknownTangentialLaw) {
  const auto before = listing(dir);
  const Result r = run_dem("bench --sample '" + sample + "' --steps 1 --tangential coulomb", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find("--tangential"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mindlin_noslip"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("coulomb"), std::string::npos) << r.err;
  EXPECT_EQ(listing(dir), before);
}

// What `dem bench` prints on stdout (and its exit code).
std::pair<int, std::string> bench_output(const std::string& args, const TempDir& dir, const std::string& env = "") {
  const std::string out_file = dir.file("bench.txt");
  return run_into(env, "bench " + args, "> '" + out_file + "' 2>&1", out_file);
}

TEST_F(Cli, BenchSaysHowFarApartItsTwoThreadsRan) {
  const auto [two_rc, two] = bench_output("--sample '" + sample + "' --steps 5 --threads 2", dir);
  ASSERT_EQ(two_rc, 0) << two;
  EXPECT_NE(two.find("ns_per_particle_step"), std::string::npos) << two;
  const std::size_t at = two.find("core_to_core_ns ");
  ASSERT_NE(at, std::string::npos) << two;
  EXPECT_GT(std::stod(two.substr(at + 16)), 1.0) << two;
  const auto [one_rc, one] = bench_output("--sample '" + sample + "' --steps 5 --threads 1", dir);
  ASSERT_EQ(one_rc, 0) << one;
  EXPECT_EQ(one.find("core_to_core_ns"), std::string::npos) << one;
}

// Under a runtime thread limit the team is smaller than the one planned
// for: the step then sums the forces on one thread, and the bench still
// accounts for the pairs' time (it used to print 0 for them).
TEST_F(Cli, BenchTimesThePairsOfATeamSmallerThanPlanned) {
  const auto [rc, text] = bench_output("--sample '" + sample + "' --steps 20 --threads 2", dir, "OMP_THREAD_LIMIT=1");
  ASSERT_EQ(rc, 0) << text;
  const std::size_t at = text.find("thread 0  kick_drift ");
  ASSERT_NE(at, std::string::npos) << text;
  const std::size_t pairs = text.find("pairs ", at);
  ASSERT_NE(pairs, std::string::npos) << text;
  EXPECT_GT(std::stod(text.substr(pairs + 6)), 0.0) << text;
  EXPECT_EQ(text.find("core_to_core_ns"), std::string::npos) << text;  // (one thread ran)
}

TEST_F(Cli, MalformedJson) {
  const std::string bad = dir.file("bad.json");
  write_text(bad, R"({ "material": { "friction": 0.5, }, "stop": { "steps": 20 )");
  expect_clean_failure(dir, run_args(bad, sample), out, "JSON");
}

TEST_F(Cli, UnknownKeyIsNamed) {
  const std::string bad = dir.file("typo.json");
  write_text(bad, R"({ "material": { "frction": 0.5 }, "control": { "type": "none" }, "stop": { "steps": 20 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "material.frction");
}

TEST_F(Cli, UnknownTopLevelKeyIsNamed) {
  const std::string bad = dir.file("typo2.json");
  write_text(bad, R"({ "control": { "type": "none" }, "stopp": { "steps": 20 }, "stop": { "steps": 20 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "stopp");
}

TEST_F(Cli, WrongTypeIsNamed) {
  const std::string bad = dir.file("type.json");
  write_text(bad, R"({ "material": { "friction": "high" }, "control": { "type": "none" }, "stop": { "steps": 20 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "material.friction");
  write_text(bad, R"({ "control": { "type": "none" }, "stop": { "steps": 2.5 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "stop.steps");
  write_text(bad, R"({ "control": { "type": "strain_rate", "rates": [1e-4, -5e-5] }, "stop": { "steps": 20 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "control.rates");
}

TEST_F(Cli, OutOfRangeValueIsNamed) {
  const std::string bad = dir.file("range.json");
  write_text(bad, R"({ "material": { "poisson_ratio": 0.7 }, "control": { "type": "none" }, "stop": { "steps": 20 } })");
  expect_clean_failure(dir, run_args(bad, sample), out, "material.poisson_ratio");
}

TEST_F(Cli, NegativeRadiusInSample) {
  const std::string bad = dir.file("negative.h5");
  write_sample(bad, {0.15e-3, -0.14e-3, 0.16e-3});
  expect_clean_failure(dir, run_args(config, bad), out, "radius");
}

TEST_F(Cli, MissingSampleFile) {
  const std::string missing = dir.file("nowhere.h5");
  expect_clean_failure(dir, run_args(config, missing), out, "nowhere.h5");
}

TEST_F(Cli, TruncatedHdf5Sample) {
  const std::string cut = dir.file("truncated.h5");
  std::filesystem::copy_file(sample, cut);
  const auto size = std::filesystem::file_size(cut);
  std::filesystem::resize_file(cut, size / 2);
  expect_clean_failure(dir, run_args(config, cut), out, "truncated.h5");
}

TEST_F(Cli, NotAnHdf5Sample) {
  const std::string text = dir.file("text.h5");
  write_text(text, "this is not HDF5\n");
  expect_clean_failure(dir, run_args(config, text), out, "text.h5");
}

TEST_F(Cli, PrepareUnknownKeyIsNamed) {
  const std::string bad = dir.file("prepare.json");
  write_text(bad, R"({ "particles": { "diameters": [3e-4], "counts": [20] }, "target_porosty": 0.41 })");
  expect_clean_failure(dir, "prepare '" + bad + "' -o '" + out + "' --quiet", out, "target_porosty");
}


// ---------------------------------------------------------------- outputs that are not plain files (issue 29)

// A refusal before any work: one line naming the problem, nothing created
// or removed, and the node at `output` still what it was.
void expect_refused_before_work(const TempDir& dir, const std::string& args, const std::string& needle) {
  const auto before = listing(dir);
  const Result r = run_dem(args, dir);
  EXPECT_EQ(r.exit_code, 1) << args << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "message does not mention '" << needle << "': " << r.err;
  EXPECT_EQ(listing(dir), before) << "files created or removed for: " << args << " / " << r.err;
}

mode_t node_type(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 ? (st.st_mode & S_IFMT) : 0;
}

TEST_F(Cli, AnOutputThatIsASymlinkIsRefused) {
  const std::string target = dir.file("target.h5"), link = dir.file("link.h5");
  write_text(target, "the target's old content");
  std::filesystem::create_symlink(target, link);
  expect_refused_before_work(dir, "run '" + config + "' --sample '" + sample + "' -o '" + link + "' --quiet",
                             "is a symbolic link to " + target);
  EXPECT_EQ(node_type(link), S_IFLNK);
  std::ifstream in(target);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "the target's old content");
  // (prepare too)
  const std::string prep = dir.file("prepare.json");
  write_text(prep, R"({ "particles": { "diameters": [3e-4], "counts": [20] } })");
  expect_refused_before_work(dir, "prepare '" + prep + "' -o '" + link + "' --quiet", "is a symbolic link");
}

TEST_F(Cli, AnOutputThatIsAFifoIsRefused) {
  const std::string fifo = dir.file("fifo.h5");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_refused_before_work(dir, "run '" + config + "' --sample '" + sample + "' -o '" + fifo + "' --quiet",
                             "is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(node_type(fifo), S_IFIFO);
}

TEST_F(Cli, AnOutputThatIsADirectoryIsRefused) {
  const std::string d = dir.file("d.h5");
  std::filesystem::create_directory(d);
  expect_refused_before_work(dir, "run '" + config + "' --sample '" + sample + "' -o '" + d + "' --quiet",
                             "is a directory, not a regular file");
  EXPECT_EQ(node_type(d), S_IFDIR);
  // A checkpoint's name that is a directory is refused as well.
  std::filesystem::create_directory(out + ".checkpoint");
  expect_refused_before_work(dir, run_args(config, sample), ".checkpoint is a directory");
}

TEST_F(Cli, AnOutputThatIsACharacterDeviceIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "mknod of a character device needs root (CI runs as root)";
  const std::string null = dir.file("null.h5");
  ASSERT_EQ(::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);  // the null device's numbers
  expect_refused_before_work(dir, "run '" + config + "' --sample '" + sample + "' -o '" + null + "' --quiet",
                             "is a character device, not a regular file");
  EXPECT_EQ(node_type(null), S_IFCHR);
}

// A FIFO as input is refused before it is opened: the open would block
// until a writer came, and no signal would stop it.
TEST_F(Cli, InputsThatAreFifosAreRefusedWithoutBlocking) {
  const std::string fifo = dir.file("in.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused_before_work(dir, "run '" + config + "' --sample '" + fifo + "' -o '" + out + "' --quiet",
                             "sample: " + fifo + " is a FIFO");
  expect_refused_before_work(dir, "run '" + fifo + "' --sample '" + sample + "' -o '" + out + "' --quiet",
                             "config: " + fifo + " is a FIFO");
  expect_refused_before_work(dir, "prepare '" + fifo + "' -o '" + out + "' --quiet", "config: " + fifo + " is a FIFO");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

// The stale-temporary cleanup once removed any OUT.tmp.PID whose pid was
// not running, the input sample included.
TEST_F(Cli, AnInputNamedLikeAStaleTemporaryIsKept) {
  const std::string input = out + ".tmp.999998";
  std::filesystem::copy_file(sample, input);
  const Result r = run_dem(run_args(config, input), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(input)) << "the input sample was deleted";
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".lock")) << "the lock file goes with the run";
}

TEST_F(Cli, ASecondRunOnALockedOutputIsRefusedNamingTheHolder) {
  const OutputLock holder(out);  // as a run in progress holds it
  expect_refused_before_work(dir, run_args(config, sample),
                             "is being written by another dem run (pid " + std::to_string(::getpid()) + " on host ");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// ---------------------------------------------------------------- runs that cannot end

TEST_F(Cli, AStopTheLoadingNeverReachesIsRefused) {
  const std::string cfg = dir.file("never.json");
  for (const char* rates : {"[0, 0, 0]", "[1e-4, 1e-4, 1e-4]"}) {
    write_text(cfg, std::string(R"({ "control": { "type": "strain_rate", "rates": )") + rates +
                        R"( }, "stop": { "eps_dev": 0.1 } })");
    expect_refused_before_work(dir, run_args(cfg, sample), "have no deviatoric part");
  }
  write_text(cfg, R"({ "control": { "type": "none" }, "stop": { "eps_dev": 0.1 } })");
  expect_refused_before_work(dir, run_args(cfg, sample), "keeps the cell fixed");
  // With a step limit beside it the run ends, and is not refused.
  write_text(cfg, R"({ "control": { "type": "strain_rate", "rates": [0, 0, 0] }, "stop": { "eps_dev": 0.1, "steps": 20 } })");
  EXPECT_EQ(run_dem(run_args(cfg, sample), dir).exit_code, 0);
}

TEST_F(Cli, AStrainThatWouldShrinkTheCellBelowTheInteractionRangeIsRefused) {
  const std::string cfg = dir.file("shrink.json");
  // Axis 2 compressed at 2/s: by eps_dev 4 (1.63 s) its side of 6 mm is
  // 0.23 mm, below twice the interaction range (2 x 0.35 mm).
  write_text(cfg, R"({ "control": { "type": "strain_rate", "rates": [-1, 2, -1] }, "stop": { "eps_dev": 4.0 } })");
  expect_refused_before_work(dir, run_args(cfg, sample), "would shrink the cell");
  // A step limit that ends the run long before is fine.
  write_text(cfg, R"({ "control": { "type": "strain_rate", "rates": [-1, 2, -1] },
                       "stop": { "eps_dev": 4.0, "steps": 2 } })");
  const Result ok = run_dem(run_args(cfg, sample), dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// ---------------------------------------------------------------- checksums

// The byte offset of a contiguous dataset's values in its file.
haddr_t offset_of(const std::string& path, const std::string& dataset) {
  h5::Handle f = h5::open_file(path);
  h5::Handle d(H5Dopen2(f, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  return H5Dget_offset(d);
}

TEST_F(Cli, AFlippedByteInASampleIsRefused) {
  ASSERT_EQ(run_dem(run_args(config, sample), dir).exit_code, 0);  // a run file: a sample with a checksum
  const std::string chained = dir.file("chained.h5"), flipped = dir.file("flipped.h5");
  std::filesystem::copy_file(out, chained);
  std::filesystem::copy_file(out, flipped);
  std::filesystem::remove(out);
  const haddr_t at = offset_of(flipped, "final/particles/velocity");
  ASSERT_NE(at, HADDR_UNDEF) << "velocity is not stored contiguously";
  {
    std::fstream f(flipped, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(at + 5));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x01);
    f.seekp(static_cast<std::streamoff>(at + 5));
    f.write(&c, 1);
  }
  expect_clean_failure(dir, run_args(config, flipped), out, "checksum mismatch");
  const Result r = run_dem(run_args(config, chained), dir);  // the same file unflipped loads
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace qs::test
