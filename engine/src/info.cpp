#include "quicksand/info.hpp"

#include <cstdio>
#include <filesystem>
#include <string>

#include "quicksand/config/run_config.hpp"
#include "quicksand/io/hdf5.hpp"
#include "quicksand/files/sample.hpp"
#include "quicksand/printable.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/timestep.hpp"

namespace qs {

namespace {

void print_state(hid_t g, const char* indent) {
  const Mat3 h = h5::read_mat3(g, "cell/h");
  const auto n = h5::dims_of(g, "particles/radius");
  std::printf("%sparticles: %llu\n", indent, static_cast<unsigned long long>(n.empty() ? 0 : n[0]));
  std::printf("%scell lengths: %.6g %.6g %.6g m, volume %.6g m^3\n", indent, h.col(0).norm(), h.col(1).norm(),
              h.col(2).norm(), h.determinant());
  if (h5::has_attr(g, "porosity")) std::printf("%sporosity: %.5f\n", indent, h5::read_attr_double(g, "porosity"));
  if (h5::has_attr(g, "mean_stress"))
    std::printf("%smean stress: %.3f kPa\n", indent, h5::read_attr_double(g, "mean_stress") / 1e3);
  if (h5::exists(g, "contacts/pairs")) {
    const auto m = h5::dims_of(g, "contacts/pairs");
    std::printf("%sneighbour pairs with history: %llu\n", indent,
                static_cast<unsigned long long>(m.empty() ? 0 : m[0]));
  }
  if (h5::has_attr(g, "tangential_law"))
    std::printf("%stangential law: %s\n", indent, printable(h5::read_attr_string(g, "tangential_law")).c_str());
}

// What the state's contacts allow (timestep.method "stiffness"), beside the
// Rayleigh time its material gives: how far a fixed fraction of T_R is from
// the packing's own limit.
void print_time_steps(const std::string& path, const std::string& config_text, bool is_run) {
  EngineSettings engine;
  try {
    engine = is_run ? read_run_config_text(config_text).engine : read_prepare_config_text(config_text).engine;
  } catch (const Error&) {
    return;  // (a config this engine cannot read: nothing to say)
  }
  Stepper stepper;
  const System s = load_sample(path, engine, stepper);
  const double t_r = rayleigh_time(s.material, s.particles.min_radius());
  const StiffnessLimit limit = stiffness_limit(s);
  std::printf("time step: Rayleigh time T_R %.4g s; the contacts' limit %.4g s = %.3f T_R (particle %zu, %s)\n",
              t_r, limit.dt_limit, limit.dt_limit / t_r, limit.particle,
              limit.rotational ? "rotation" : "translation");
}

}  // namespace

int info_command(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + " does not exist");
  h5::Handle f = h5::open_file(path);
  const bool is_run = h5::exists(f, "series");
  std::printf("%s: %s\n", path.c_str(), is_run ? (h5::exists(f, "resume") ? "checkpoint" : "run file") : "sample file");
  if (h5::has_attr(f, "engine_version"))
    std::printf("engine version: %s\n", printable(h5::read_attr_string(f, "engine_version")).c_str());
  if (is_run) {
    h5::Handle s = h5::open_group(f, "series");
    const auto n = h5::length_of(s, "step");
    std::printf("series: %llu rows\n", static_cast<unsigned long long>(n));
    if (n > 0) {
      const auto eps = h5::read_doubles(s, "eps_dev", {n});
      const auto p = h5::read_doubles(s, "p", {n});
      const auto q = h5::read_doubles(s, "q", {n});
      const auto rf = h5::read_doubles(s, "RF", {n});
      const auto step = h5::read_int64s(s, "step", {n});
      std::printf("  first: step %lld eps_dev %.5f p' %.3f kPa q %.3f kPa RF %.4f\n",
                  static_cast<long long>(step[0]), eps[0], p[0] / 1e3, q[0] / 1e3, rf[0]);
      std::printf("  last:  step %lld eps_dev %.5f p' %.3f kPa q %.3f kPa RF %.4f\n",
                  static_cast<long long>(step[n - 1]), eps[n - 1], p[n - 1] / 1e3, q[n - 1] / 1e3, rf[n - 1]);
    }
    if (h5::has_attr(f, "threads")) std::printf("threads: %lld\n", static_cast<long long>(h5::read_attr_int(f, "threads")));
    if (h5::has_attr(f, "wall_seconds")) std::printf("wall time: %.1f s\n", h5::read_attr_double(f, "wall_seconds"));
    h5::Handle fin = h5::open_group(f, "final");
    std::printf("final state:\n");
    print_state(fin, "  ");
  } else {
    print_state(f, "");
    if (h5::exists(f, "calibration")) {
      h5::Handle c = h5::open_group(f, "calibration");
      const auto n = h5::length_of(c, "porosity");
      const auto mu = h5::read_doubles(c, "compaction_friction", {n});
      const auto por = h5::read_doubles(c, "porosity", {n});
      std::printf("calibration trials (compaction friction -> porosity):\n");
      for (std::size_t k = 0; k < n; ++k) std::printf("  %.4f -> %.5f\n", mu[k], por[k]);
    }
  }
  if (h5::has_attr(f, "config")) {
    const std::string config = h5::read_attr_string(f, "config");
    print_time_steps(path, config, is_run);
    std::printf("config: %s\n", printable(config).c_str());
  }
  return 0;
}

}  // namespace qs
