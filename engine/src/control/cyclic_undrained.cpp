#include "quicksand/control/cyclic_undrained.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quicksand/io/checkpoint_group.hpp"
#include "quicksand/io/json_reader.hpp"
#include "quicksand/measure/strain.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/system.hpp"

namespace qs {

CyclicUndrained::Settings CyclicUndrained::read(JsonReader& keys) {
  Settings s;
  s.csr = keys.number("csr", -1.0, 1e-6, 10.0);
  if (s.csr < 0.0) keys.fail("csr", "is required (the cyclic stress ratio q_cyc / (2 p'_0))");
  s.rate = keys.number("rate", s.rate, 1e-12, 1e3);
  const std::string path = keys.string("path", "triaxial");
  if (path != "triaxial" && path != "plane_strain") keys.fail("path", "must be \"triaxial\" or \"plane_strain\"");
  s.plane_strain = path == "plane_strain";
  s.max_cycles = static_cast<int>(keys.integer("max_cycles", s.max_cycles, 1, 1'000'000));
  JsonReader l = keys.object("liquefaction");
  s.double_amplitude = l.number("double_amplitude", s.double_amplitude, 0.0, 10.0);
  s.p_ratio = l.number("p_ratio", s.p_ratio, 0.0, 1.0);
  const std::string end = l.string("end", "first");
  if (end != "first" && end != "all") l.fail("end", "must be \"first\" or \"all\"");
  s.end_when_all = end == "all";
  l.finish();
  return s;
}

CyclicUndrained::CyclicUndrained(const Settings& s, const LoadingStart& start)
    : s_(s), h_start_(start.h_start), start_step_(start.start_step), dt_(start.state.dt) {
  pattern_ = s.plane_strain ? std::array<double, 3>{1.0, 0.0, -1.0} : std::array<double, 3>{1.0, -0.5, -0.5};
  p0_ = mean_contact_stress(start.state);
  q_cyc_ = 2.0 * s.csr * p0_;
}

void CyclicUndrained::check_liquefaction(double axial_strain, double p) {
  half_min_ = std::min(half_min_, axial_strain);
  half_max_ = std::max(half_max_, axial_strain);
  const double double_amplitude = std::max(half_max_, previous_max_) - std::min(half_min_, previous_min_);
  if (s_.double_amplitude > 0.0 && double_amplitude >= s_.double_amplitude) strain_met_ = true;
  if (s_.p_ratio > 0.0 && p < s_.p_ratio * p0_) p_met_ = true;
  const bool strain_on = s_.double_amplitude > 0.0, p_on = s_.p_ratio > 0.0;
  if (s_.end_when_all)
    liquefied_ = (strain_on || p_on) && (!strain_on || strain_met_) && (!p_on || p_met_);
  else
    liquefied_ = strain_met_ || p_met_;
}

void CyclicUndrained::after_step(const System& system) {
  const Mat3 sigma = contact_stress(system);
  const Vec3 principal = principal_values(sigma);
  const double lateral = s_.plane_strain ? sigma(2, 2) : 0.5 * (sigma(1, 1) + sigma(2, 2));
  const double q = deviatoric_stress(principal);
  const double q_signed = sigma(0, 0) >= lateral ? q : -q;
  const double axial = log_strain(system.cell.h(), h_start_)[0];
  check_liquefaction(axial, mean_stress(principal));
  // A reversal at the stress limit starts a new half cycle.
  reversed_ = (direction_ > 0 && q_signed >= q_cyc_) || (direction_ < 0 && q_signed <= -q_cyc_);
  if (reversed_) {
    direction_ = -direction_;
    ++reversals_;
    previous_min_ = half_min_;
    previous_max_ = half_max_;
    half_min_ = half_max_ = axial;
  }
}

void CyclicUndrained::apply(System& system) {
  // The cell from the net axial strain, exact in the step count (the volume
  // stays constant to round-off over any number of cycles); a new step size
  // (timestep.method "stiffness") starts counting anew.
  if (system.dt != dt_) {
    strain_before_ += static_cast<double>(net_steps_) * s_.rate * dt_;
    net_steps_ = 0;
    dt_ = system.dt;
  }
  net_steps_ += direction_;
  const double e = strain_before_ + static_cast<double>(net_steps_) * s_.rate * dt_;
  Mat3 L = Mat3::Zero(), stretch = Mat3::Zero();
  for (int a = 0; a < 3; ++a) {
    L(a, a) = -direction_ * s_.rate * pattern_[a];
    stretch(a, a) = std::exp(-e * pattern_[a]);
  }
  system.cell.set_velocity_gradient(L);
  system.cell.set_h(stretch * h_start_);
}

bool CyclicUndrained::finished() const { return liquefied_ || reversals_ / 2 >= s_.max_cycles; }

std::vector<double> CyclicUndrained::series_values() const {
  return {static_cast<double>(reversals_ / 2), static_cast<double>(reversals_)};
}

void CyclicUndrained::save(CheckpointGroup& group) const {
  group.write("p0", p0_);
  group.write("q_cyc", q_cyc_);
  group.write("direction", static_cast<std::int64_t>(direction_));
  group.write("net_steps", static_cast<std::int64_t>(net_steps_));
  group.write("net_steps_dt", dt_);
  group.write("strain_before", strain_before_);
  group.write("reversals", static_cast<std::int64_t>(reversals_));
  const double range[4] = {half_min_, half_max_, previous_min_, previous_max_};
  group.write("axial_ranges", range, 4, "1");
  group.write("liquefied", static_cast<std::int64_t>(liquefied_));
  group.write("strain_met", static_cast<std::int64_t>(strain_met_));
  group.write("p_met", static_cast<std::int64_t>(p_met_));
  group.write("reversed", static_cast<std::int64_t>(reversed_));
}

void CyclicUndrained::restore(const CheckpointGroup& group) {
  p0_ = group.read_double("p0");
  q_cyc_ = group.read_double("q_cyc");
  direction_ = group.read_int("direction") > 0 ? 1 : -1;
  net_steps_ = group.read_int("net_steps");
  if (group.has_value("net_steps_dt")) {  // (absent: a checkpoint from before variable steps)
    dt_ = group.read_double("net_steps_dt");
    strain_before_ = group.read_double("strain_before");
  }
  reversals_ = static_cast<int>(group.read_int("reversals"));
  const auto range = group.read_doubles("axial_ranges", 4);
  half_min_ = range[0];
  half_max_ = range[1];
  previous_min_ = range[2];
  previous_max_ = range[3];
  liquefied_ = group.read_int("liquefied") != 0;
  strain_met_ = group.read_int("strain_met") != 0;
  p_met_ = group.read_int("p_met") != 0;
  reversed_ = group.read_int("reversed") != 0;
}

std::string CyclicUndrained::describe() const {
  std::ostringstream o;
  o << "cyclic_undrained CSR " << s_.csr << " (q_cyc " << q_cyc_ / 1e3 << " kPa), " << s_.rate << " 1/s, "
    << (s_.plane_strain ? "plane strain" : "triaxial");
  return o.str();
}

}  // namespace qs
