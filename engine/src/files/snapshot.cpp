#include "quicksand/files/snapshot.hpp"

#include <cmath>
#include <cstdio>

#include "quicksand/system.hpp"

namespace qs {

std::string snapshot_name(std::size_t k) {
  char name[24];
  std::snprintf(name, sizeof name, "%05zu", k);
  return name;
}

Snapshot take_snapshot(const System& s, double eps_dev, double rf) {
  const PairResults& results = s.pair_results();
  Snapshot snap;
  snap.step = static_cast<std::int64_t>(s.step);
  snap.time = s.time;
  snap.eps_dev = eps_dev;
  snap.RF = rf;
  snap.h = s.cell.h();
  const Particles& p = s.particles;
  snap.radius = p.radius;
  snap.velocity = p.u;
  snap.angular_velocity = p.omega;
  snap.position.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 f = p.s[i];
    for (int a = 0; a < 3; ++a) f[a] -= std::floor(f[a]);
    snap.position[i] = s.cell.to_cartesian(f);
  }
  const NeighborList& nl = s.neighbors;
  for (std::size_t c = 0; c < nl.size(); ++c) {
    if (results.overlap[c] <= 0.0) continue;
    const std::uint32_t i = nl.first[c], j = nl.second[c];
    snap.pairs.push_back(i);
    snap.pairs.push_back(j);
    const Vec3 n = s.contact_normal(c);
    snap.branch.push_back(n * (p.radius[i] + p.radius[j] - results.overlap[c]));
    const Vec3& f = results.force[c];
    snap.normal_force.push_back(-f.dot(n));
    snap.tangential_force.push_back(f - f.dot(n) * n);
    snap.sliding.push_back(nl.state[c].sliding);
  }
  return snap;
}

void write_snapshot(hid_t parent, const std::string& name, const Snapshot& snap) {
  h5::Handle g = h5::create_group(parent, name);
  h5::write_attr(g, "step", snap.step);
  h5::write_attr(g, "time", snap.time);
  h5::write_attr(g, "eps_dev", snap.eps_dev);
  h5::write_attr(g, "RF", snap.RF);
  h5::write_mat3(g, "h", snap.h, "m");
  const hsize_t n = snap.radius.size(), c = snap.normal_force.size();
  // The arrays deflated: snapshots are most of a run file.
  constexpr h5::Storage z = h5::Storage::deflated;
  h5::write_vec3s(g, "position", snap.position, "m", z);
  h5::write_doubles(g, "radius", snap.radius.data(), {n}, "m", z);
  h5::write_vec3s(g, "velocity", snap.velocity, "m/s", z);
  h5::write_vec3s(g, "angular_velocity", snap.angular_velocity, "rad/s", z);
  h5::write_int64s(g, "pairs", snap.pairs.data(), {c, 2}, "1", z);
  h5::write_vec3s(g, "branch", snap.branch, "m", z);
  h5::write_doubles(g, "normal_force", snap.normal_force.data(), {c}, "N", z);
  h5::write_vec3s(g, "tangential_force", snap.tangential_force, "N", z);
  h5::write_int8s(g, "sliding", snap.sliding.data(), {c}, "1", z);
}

Snapshot read_snapshot(hid_t g) {
  Snapshot snap;
  snap.step = h5::read_attr_int(g, "step");
  snap.time = h5::read_attr_double(g, "time");
  snap.eps_dev = h5::read_attr_double(g, "eps_dev");
  snap.RF = h5::read_attr_double(g, "RF");
  snap.h = h5::read_mat3(g, "h");
  const hsize_t n = h5::length_of(g, "radius");
  const hsize_t c = h5::length_of(g, "normal_force");
  snap.radius = h5::read_doubles(g, "radius", {n});
  snap.position = h5::read_vec3s(g, "position", n);
  snap.velocity = h5::read_vec3s(g, "velocity", n);
  snap.angular_velocity = h5::read_vec3s(g, "angular_velocity", n);
  snap.pairs = h5::read_int64s(g, "pairs", {c, 2});
  snap.branch = h5::read_vec3s(g, "branch", c);
  snap.normal_force = h5::read_doubles(g, "normal_force", {c});
  snap.tangential_force = h5::read_vec3s(g, "tangential_force", c);
  snap.sliding = h5::read_int8s(g, "sliding", {c});
  return snap;
}

}  // namespace qs
