#include "quicksand/run_end_check.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "quicksand/control/fixed_cell.hpp"
#include "quicksand/control/strain_rate.hpp"
#include "quicksand/measure/strain.hpp"

namespace qs {

namespace {

std::string number(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

// The pairwise differences of a principal strain vector: eps_dev is their
// norm over sqrt(3) (measure/strain.hpp).
Vec3 differences(const Vec3& e) { return Vec3(e[0] - e[1], e[0] - e[2], e[1] - e[2]); }

// Seconds until a strain path e(t) = e_now + rates t reaches eps_dev
// `target` (infinity when it never does).
double time_to_eps_dev(const Vec3& e_now, const Vec3& rates, double target) {
  const Vec3 d0 = differences(e_now), dr = differences(rates);
  const double a = dr.squaredNorm() / 3.0, b = 2.0 * d0.dot(dr) / 3.0, c = d0.squaredNorm() / 3.0 - target * target;
  if (c >= 0.0) return 0.0;
  if (a == 0.0) return std::numeric_limits<double>::infinity();
  return (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

}  // namespace

void require_reachable_end(const RunConfig& cfg, const System& sys, const Control& control, const Mat3& h_reference) {
  const StopSettings& stop = cfg.stop;
  if (cfg.control.ends_by_itself() || stop.converged) return;
  const Vec3 e_now = log_strain(sys.cell.h(), h_reference);
  const double eps_now = deviatoric_strain(e_now);
  const bool eps_pending = stop.eps_dev && eps_now < *stop.eps_dev;
  const bool other_stop = stop.steps || stop.time;
  if (dynamic_cast<const FixedCell*>(&control)) {
    if (eps_pending && !other_stop)
      throw Error("run: control.type \"none\" keeps the cell fixed, so stop.eps_dev " + number(*stop.eps_dev) +
                  " is never reached: the run would not end (give stop.steps or stop.time)");
    return;
  }
  const auto* path = dynamic_cast<const StrainRateControl*>(&control);
  if (!path) return;
  const Vec3& rates = path->rates();
  double t_end = std::numeric_limits<double>::infinity();
  if (stop.eps_dev) t_end = std::min(t_end, time_to_eps_dev(e_now, rates, *stop.eps_dev));
  if (stop.time) t_end = std::min(t_end, std::max(0.0, *stop.time - sys.time));
  if (stop.steps && static_cast<std::uint64_t>(*stop.steps) > sys.step)
    t_end = std::min(t_end, static_cast<double>(static_cast<std::uint64_t>(*stop.steps) - sys.step) * sys.dt);
  else if (stop.steps)
    t_end = 0.0;
  const std::string rates_text = "(" + number(rates[0]) + ", " + number(rates[1]) + ", " + number(rates[2]) + ")";
  if (!std::isfinite(t_end))
    throw Error("run: control.rates " + rates_text + " have no deviatoric part, so eps_dev stays " +
                number(eps_now) + " and stop.eps_dev " + number(*stop.eps_dev) +
                " is never reached: the run would not end (give rates that differ, or stop.steps or stop.time)");
  // The cell at the run's end, against the neighbour list's limit.
  const double cutoff = 2.0 * sys.particles.max_radius() + sys.neighbors.skin;
  Mat3 stretch = Mat3::Zero();
  for (int a = 0; a < 3; ++a) stretch(a, a) = std::exp(-rates[a] * t_end);
  const Mat3 h_end = stretch * sys.cell.h();
  double narrowest = 0.0;
  try {
    narrowest = Cell(h_end).face_distances().minCoeff();
  } catch (const Error&) {
    narrowest = 0.0;  // (collapsed to a singular cell)
  }
  if (!(narrowest >= 2.0 * cutoff)) {
    const double eps_end = deviatoric_strain(e_now + rates * t_end);
    throw Error("run: control.rates " + rates_text + " would shrink the cell to a face distance of " +
                number(narrowest) + " m by the run's end (eps_dev " + number(eps_end) + ", " + number(t_end) +
                " s), below twice the interaction range (2 x " + number(cutoff) +
                " m): the run would stop there; give a smaller stop or a larger sample");
  }
}

}  // namespace qs
