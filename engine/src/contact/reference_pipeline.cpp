#include "quicksand/contact/reference_pipeline.hpp"

#include "quicksand/system.hpp"

namespace qs {

void reference_forces(System& s, double history_dt) {
  s.contact.visit([&](auto normal, auto damping, auto tangential) {
    const ReferencePipeline<typename decltype(normal)::type, typename decltype(damping)::type,
                            typename decltype(tangential)::type>
        pipeline(s.material, s.contact);
    Particles& p = s.particles;
    NeighborList& nl = s.neighbors;
    PairResults& r = s.restored_pair_results();
    const std::size_t m = nl.size();
    r.force.assign(m, Vec3::Zero());
    r.overlap.assign(m, 0.0);
    r.moment.assign(m, Vec3::Zero());
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.force[i].setZero();
      p.torque[i].setZero();
    }
    const Mat3& h = s.cell.h();
    for (std::size_t c = 0; c < m; ++c) {
      const std::uint32_t i = nl.first[c], j = nl.second[c];
      PairKinematics k;
      k.branch = h * ((p.s[j] + nl.shift[c].vector().cast<double>()) - p.s[i]);
      k.ri = p.radius[i];
      k.rj = p.radius[j];
      k.mi = p.mass[i];
      k.mj = p.mass[j];
      k.du = p.u[j] - p.u[i];
      k.wi = p.omega[i];
      k.wj = p.omega[j];
      k.velocity_gradient = s.cell.velocity_gradient();
      bool touched = nl.touching[c] != 0;
      const PairForces f = pipeline.evaluate(k, nl.state[c], touched, history_dt);
      nl.touching[c] = touched ? 1 : 0;
      r.force[c] = f.force_on_i;
      r.overlap[c] = f.overlap;
      r.moment[c] = f.moment;
      // (Each particle's sum in ascending pair order; a pair apart adds zeros.)
      p.force[i] += f.force_on_i;
      p.torque[i] += (k.ri - 0.5 * f.overlap) * f.moment;
      p.force[j] -= f.force_on_i;
      p.torque[j] += (k.rj - 0.5 * f.overlap) * f.moment;
    }
  });
}

}  // namespace qs
