#include "quicksand/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace qs {

TrialPorosity trial_porosity(double sample, bool arrested, double target, double aim_offset) {
  return {sample, arrested ? std::min(sample, target) - aim_offset : sample};
}

std::size_t calibrate_compaction_friction(double target, double aim_offset, const PrepareSettings& settings,
                                          double friction_max,
                                          const std::function<TrialPorosity(double)>& run_trial) {
  const double tol = settings.porosity_tolerance;
  // The search inverts the curve at the aim; the samples are judged at the target.
  const double aim = target - aim_offset;
  std::vector<double> tried, samples, curve;
  auto run = [&](double mu) {
    const TrialPorosity t = run_trial(mu);
    tried.push_back(mu);
    samples.push_back(t.sample);
    curve.push_back(t.curve);
    return t.curve;
  };
  auto best_index = [&]() {
    std::size_t best = 0;
    for (std::size_t k = 1; k < samples.size(); ++k)
      if (std::abs(samples[k] - target) < std::abs(samples[best] - target)) best = k;
    return best;
  };
  auto closest_to_aim = [&]() {
    double gap = std::abs(curve[0] - aim);
    for (double n : curve) gap = std::min(gap, std::abs(n - aim));
    return gap;
  };
  // Porosity grows with the compaction friction. Secant steps from a first
  // guess; once the aim is bracketed, regula falsi (Illinois variant).
  const double lo_bound = settings.friction_min, hi_bound = friction_max;
  std::optional<std::pair<double, double>> below, above;  // (mu, n) on each side of the aim
  auto record = [&](double mu, double n) {
    if (n < aim && (!below || mu > below->first)) below = std::make_pair(mu, n);
    if (n >= aim && (!above || mu < above->first)) above = std::make_pair(mu, n);
  };
  const auto& prior = settings.prior_curve();
  // The prior curve, inverted at the aim, and its slope there.
  std::size_t k = 1;
  while (k + 1 < prior.size() && prior[k].second < aim) ++k;
  double slope = (prior[k].second - prior[k - 1].second) / (prior[k].first - prior[k - 1].first);
  double mu = std::clamp(prior[k - 1].first + (aim - prior[k - 1].second) / slope, lo_bound, hi_bound);
  double n = run(mu);
  record(mu, n);
  int stale_side = 0;
  int stalls = 0;
  while (std::abs(samples[best_index()] - target) > tol && static_cast<int>(samples.size()) < settings.max_trials) {
    double next;
    if (below && above) {
      double f_lo = below->second - aim, f_hi = above->second - aim;
      if (stale_side == -1) f_lo *= 0.5;
      if (stale_side == +1) f_hi *= 0.5;
      next = below->first - f_lo * (above->first - below->first) / (f_hi - f_lo);
      // Scatter can invert the bracket (a looser sample from the lower mu_c).
      const double lo = std::min(below->first, above->first), hi = std::max(below->first, above->first);
      const double margin = 0.05 * (hi - lo);
      next = std::clamp(next, lo + margin, hi - margin);
    } else {
      if ((n < aim && mu >= hi_bound) || (n >= aim && mu <= lo_bound)) {
        char msg[256];
        std::snprintf(msg, sizeof msg,
                      "prepare: target_porosity %.4f is not reachable: compaction friction %.3f gives %.4f "
                      "(reachable range lies %s; widen prepare.friction_min/friction_max)",
                      target, mu, n, n < aim ? "below it" : "above it");
        throw Error(msg);
      }
      next = std::clamp(mu + (aim - n) / slope, lo_bound, hi_bound);
    }
    // The same mu_c again would give the same sample (the gas is seeded):
    // the search has resolved mu_c as far as the scatter allows.
    if (std::any_of(tried.begin(), tried.end(), [&](double t) { return std::abs(t - next) < 1e-4; })) break;
    const double best_gap = closest_to_aim();
    const bool was_bracketed = below && above;
    const double n_next = run(next);
    record(next, n_next);
    // Outside a bracket, a trial that gets no closer to the aim than the
    // best one means the porosity has saturated in mu_c (frictional packings
    // cannot be made arbitrarily loose): twice in a row, the target is out of
    // reach. A trial that lands on the other side of the aim brackets it
    // instead, however far it lands (the porosity of one compaction scatters
    // by ~0.002 at 3600 spheres: mu_c 0.231 once gave a looser sample than 0.25).
    if (!(below && above)) {
      stalls = std::abs(n_next - aim) >= best_gap ? stalls + 1 : 0;
      if (stalls >= 2) {
        const auto [n_min, n_max] = std::minmax_element(samples.begin(), samples.end());
        char msg[320];
        std::snprintf(msg, sizeof msg,
                      "prepare: target_porosity %.4f is not reachable: the porosity saturates in the compaction "
                      "friction; trials reached %.4f..%.4f (see the trial lines above)",
                      target, *n_min, *n_max);
        throw Error(msg);
      }
      const double s_est = (n_next - n) / (next - mu);
      if (s_est > 0.0) slope = s_est;
    }
    if (was_bracketed) stale_side = (n_next < aim) ? +1 : -1;
    mu = next;
    n = n_next;
  }
  const std::size_t chosen = best_index();
  if (std::abs(samples[chosen] - target) > 2.0 * tol)
    throw Error("prepare: porosity calibration did not reach " + std::to_string(target) + " within " +
                std::to_string(2.0 * tol) + " in " + std::to_string(samples.size()) + " trials (best " +
                std::to_string(samples[chosen]) + "); raise prepare.max_trials");
  return chosen;
}

}  // namespace qs
