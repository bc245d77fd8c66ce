#include "quicksand/io/sample.hpp"

#include <cmath>
#include <filesystem>

#include "quicksand/io/config.hpp"
#include "quicksand/measure/observables.hpp"
#include "quicksand/measure/stress.hpp"
#include "quicksand/version.hpp"

namespace qs {

namespace {

constexpr std::size_t kMaxSampleParticles = 50'000'000;

template <class F>
std::vector<double> flatten(std::size_t n, F f) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = f(i);
  return v;
}

}  // namespace

void write_state(hid_t group, const System& s, const std::string& config_text) {
  s.require_measurable("a sample file");
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  {
    h5::Handle g = h5::create_group(group, "cell");
    h5::write_mat3(g, "h", s.cell.h());
    h5::write_mat3(g, "velocity_gradient", s.cell.velocity_gradient());
  }
  {
    h5::Handle g = h5::create_group(group, "particles");
    std::vector<Vec3> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = s.cell.to_cartesian(p.s[i]);
    h5::write_vec3s(g, "position", x);
    h5::write_doubles(g, "radius", p.radius.data(), {n});
    h5::write_vec3s(g, "velocity", p.u);
    h5::write_vec3s(g, "angular_velocity", p.omega);
    // Exact continuation: the fractional positions and last forces themselves.
    h5::write_vec3s(g, "fractional_position", p.s);
    h5::write_vec3s(g, "force", p.force);
    h5::write_vec3s(g, "torque", p.torque);
  }
  {
    const NeighborList& nl = s.neighbors;
    const std::size_t m = nl.size();
    h5::Handle g = h5::create_group(group, "contacts");
    std::vector<std::int64_t> pairs(2 * m), shift(3 * m);
    std::vector<std::int8_t> mode(m), sliding(m), touching(m);
    for (std::size_t c = 0; c < m; ++c) {
      pairs[2 * c] = nl.first[c];
      pairs[2 * c + 1] = nl.second[c];
      for (int a = 0; a < 3; ++a) shift[3 * c + a] = nl.shift[c][a];
      mode[c] = nl.state[c].mode;
      sliding[c] = nl.state[c].sliding;
      touching[c] = static_cast<std::int8_t>(nl.touching[c]);
    }
    h5::write_int64s(g, "pairs", pairs.data(), {m, 2});
    h5::write_int64s(g, "shift", shift.data(), {m, 3});
    std::vector<Vec3> tf(m), axis(m);
    for (std::size_t c = 0; c < m; ++c) {
      tf[c] = nl.state[c].tangential_force;
      axis[c] = nl.state[c].axis;
    }
    h5::write_vec3s(g, "tangential_force", tf);
    h5::write_vec3s(g, "axis", axis);
    auto scalar = [&](const char* name, auto get) {
      const auto v = flatten(m, get);
      h5::write_doubles(g, name, v.data(), {m});
    };
    scalar("t_star", [&](std::size_t c) { return nl.state[c].t_star; });
    scalar("t_2star", [&](std::size_t c) { return nl.state[c].t_2star; });
    scalar("normal_force_prev", [&](std::size_t c) { return nl.state[c].normal_force_prev; });
    h5::write_int8s(g, "mode", mode.data(), {m});
    h5::write_int8s(g, "sliding", sliding.data(), {m});
    h5::write_int8s(g, "touching", touching.data(), {m});
    h5::write_vec3s(g, "force", s.pair_force);
    std::vector<Vec3> normal(m);
    for (std::size_t c = 0; c < m; ++c) normal[c] = s.contact_normal(c);
    h5::write_vec3s(g, "normal", normal);
    h5::write_doubles(g, "overlap", s.pair_overlap.data(), {m});
    h5::write_vec3s(g, "moment", s.pair_moment);
    h5::write_attr(g, "skin", nl.skin);
    h5::write_vec3s(g, "reference_position", nl.reference_positions());
    h5::write_mat3(g, "reference_h", nl.reference_h());
  }
  const Vec3 principal = principal_values(contact_stress(s));
  h5::write_attr(group, "porosity", porosity(s));
  h5::write_attr(group, "mean_stress", mean_stress(principal));
  h5::write_attr(group, "config", config_text);
  h5::write_attr(group, "engine_version", std::string(engine_version()));
  h5::write_attr(group, "tangential_law", std::string(to_string(s.law)));
  h5::write_attr(group, "step", static_cast<std::int64_t>(s.step));
  h5::write_attr(group, "time", s.time);
  h5::write_attr(group, "dt", s.dt);
  h5::write_attr(group, "friction", s.material.friction);
}

namespace {

constexpr std::size_t kMaxSampleContacts = 1'000'000'000;  // pair indices are 32-bit

// Fractional coordinates a sample may hold: the engine wraps into [0, 1);
// a hand-made sample may be a little outside. NaN fails too.
bool inside_cell(const Vec3& s) {
  for (int a = 0; a < 3; ++a)
    if (!(s[a] >= -0.25 && s[a] <= 1.25)) return false;
  return true;
}

Cell read_cell(hid_t group, const std::string& name) {
  const Mat3 h = h5::read_mat3(group, name);
  try {
    return Cell(h);
  } catch (const Error& e) {
    throw Error("sample: " + name + ": " + e.what());
  }
}

// Contact pairs are sorted by (i, j, shift), each at most once.
int compare_pairs(std::int64_t i0, std::int64_t j0, const std::int64_t* k0, std::int64_t i1, std::int64_t j1,
                  const std::int64_t* k1) {
  if (i0 != i1) return i0 < i1 ? -1 : 1;
  if (j0 != j1) return j0 < j1 ? -1 : 1;
  for (int a = 0; a < 3; ++a)
    if (k0[a] != k1[a]) return k0[a] < k1[a] ? -1 : 1;
  return 0;
}

}  // namespace

bool read_state(hid_t group, System& s) {
  s.cell = read_cell(group, "cell/h");
  const std::size_t n = h5::length_of(group, "particles/radius");
  if (n < 1 || n > kMaxSampleParticles)
    throw Error("sample: particles/radius holds " + std::to_string(n) + " particles (allowed 1.." +
                std::to_string(kMaxSampleParticles) + ")");
  const auto radius = h5::read_doubles(group, "particles/radius", {n});
  s.particles.resize_with_radii(radius, s.material);
  Particles& p = s.particles;
  const auto x = h5::read_vec3s(group, "particles/position", n);
  const bool exact = h5::exists(group, "particles/fractional_position");
  p.s = exact ? h5::read_vec3s(group, "particles/fractional_position", n) : std::vector<Vec3>(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!exact) p.s[i] = s.cell.to_fractional(x[i]);
    if (!inside_cell(p.s[i])) throw Error("sample: particle " + std::to_string(i) + " lies outside the cell");
  }
  if (h5::exists(group, "particles/velocity")) p.u = h5::read_vec3s(group, "particles/velocity", n);
  if (h5::exists(group, "particles/angular_velocity"))
    p.omega = h5::read_vec3s(group, "particles/angular_velocity", n);
  if (h5::exists(group, "cell/velocity_gradient"))
    s.cell.set_velocity_gradient(h5::read_mat3(group, "cell/velocity_gradient"));
  if (h5::has_attr(group, "step")) {
    const std::int64_t step = h5::read_attr_int(group, "step");
    if (step < 0) throw Error("sample: attribute step is negative (" + std::to_string(step) + ")");
    s.step = static_cast<std::uint64_t>(step);
  }
  if (h5::has_attr(group, "time")) {
    s.time = h5::read_attr_double(group, "time");
    if (!std::isfinite(s.time) || s.time < 0) throw Error("sample: attribute time must be finite and >= 0");
  }
  if (!h5::exists(group, "contacts/pairs")) return false;

  const auto cdims = h5::dims_of(group, "contacts/pairs");
  if (cdims.size() != 2 || cdims[1] != 2) throw Error("sample: contacts/pairs must be M x 2");
  const std::size_t m = cdims[0];
  if (m > kMaxSampleContacts)
    throw Error("sample: contacts/pairs holds " + std::to_string(m) + " pairs (allowed 0.." +
                std::to_string(kMaxSampleContacts) + ")");
  const auto pairs = h5::read_int64s(group, "contacts/pairs", {m, 2});
  const auto shift = h5::read_int64s(group, "contacts/shift", {m, 3});
  // Check the pairs before reading the rest (M bounds nothing else).
  for (std::size_t c = 0; c < m; ++c) {
    const std::int64_t i = pairs[2 * c], j = pairs[2 * c + 1];
    if (i < 0 || j < 0 || i >= static_cast<std::int64_t>(n) || j >= static_cast<std::int64_t>(n) || i >= j)
      throw Error("sample: contacts/pairs row " + std::to_string(c) + " is not a valid pair i < j < N");
    for (int a = 0; a < 3; ++a)
      if (shift[3 * c + a] < -2 || shift[3 * c + a] > 2)
        throw Error("sample: contacts/shift row " + std::to_string(c) + " is out of range");
    if (c > 0) {
      const int order = compare_pairs(pairs[2 * c - 2], pairs[2 * c - 1], &shift[3 * c - 3], i, j, &shift[3 * c]);
      if (order == 0) throw Error("sample: contacts/pairs row " + std::to_string(c) + " repeats the previous pair");
      if (order > 0)
        throw Error("sample: contacts/pairs are not sorted (row " + std::to_string(c) +
                    " comes before the previous row in (i, j, shift) order)");
    }
  }
  const auto tf = h5::read_vec3s(group, "contacts/tangential_force", m);
  const auto axis = h5::read_vec3s(group, "contacts/axis", m);
  const auto t1 = h5::read_doubles(group, "contacts/t_star", {m});
  const auto t2 = h5::read_doubles(group, "contacts/t_2star", {m});
  const auto nprev = h5::read_doubles(group, "contacts/normal_force_prev", {m});
  const auto mode = h5::read_int8s(group, "contacts/mode", {m});
  const auto sliding = h5::read_int8s(group, "contacts/sliding", {m});
  const auto touching = h5::read_int8s(group, "contacts/touching", {m});
  std::vector<std::uint32_t> first(m), second(m);
  std::vector<ImageShift> k(m);
  std::vector<ContactState> st(m);
  std::vector<std::uint8_t> touching_now(m);
  for (std::size_t c = 0; c < m; ++c) {
    first[c] = static_cast<std::uint32_t>(pairs[2 * c]);
    second[c] = static_cast<std::uint32_t>(pairs[2 * c + 1]);
    k[c] = ImageShift(Vec3i(static_cast<int>(shift[3 * c]), static_cast<int>(shift[3 * c + 1]),
                            static_cast<int>(shift[3 * c + 2])));
    if (mode[c] < 0 || mode[c] > 2) throw Error("sample: contacts/mode row " + std::to_string(c) + " is not 0, 1 or 2");
    st[c].tangential_force = tf[c];
    st[c].axis = axis[c];
    st[c].t_star = t1[c];
    st[c].t_2star = t2[c];
    st[c].normal_force_prev = nprev[c];
    st[c].mode = mode[c];
    st[c].sliding = sliding[c] != 0;
    touching_now[c] = touching[c] != 0;
  }
  NeighborList& nl = s.neighbors;
  h5::Handle g = h5::open_group(group, "contacts");
  if (h5::has_attr(g, "skin")) {  // (before the restore, which chooses the candidates with it)
    nl.skin = h5::read_attr_double(g, "skin");
    if (!std::isfinite(nl.skin) || nl.skin < 0) throw Error("sample: attribute contacts/skin must be finite and >= 0");
  }
  nl.restore(p, s.cell, std::move(first), std::move(second), std::move(k), std::move(st),
             std::move(touching_now));
  if (!h5::exists(group, "contacts/force") || !exact) return false;
  // The full state: pair results, particle forces and the list's reference.
  s.pair_force = h5::read_vec3s(group, "contacts/force", m);
  h5::read_vec3s(group, "contacts/normal", m);  // checked; the engine recomputes normals from the positions
  s.pair_overlap = h5::read_doubles(group, "contacts/overlap", {m});
  s.pair_moment = h5::read_vec3s(group, "contacts/moment", m);
  p.force = h5::read_vec3s(group, "particles/force", n);
  p.torque = h5::read_vec3s(group, "particles/torque", n);
  const auto reference = h5::read_vec3s(group, "contacts/reference_position", n);
  for (std::size_t i = 0; i < n; ++i)
    if (!inside_cell(reference[i]))
      throw Error("sample: contacts/reference_position row " + std::to_string(i) + " lies outside the cell");
  nl.set_reference(reference, read_cell(group, "contacts/reference_h").h());
  return true;
}

System load_sample(const std::string& path, const EngineSettings& engine) {
  if (!std::filesystem::exists(path)) throw Error("sample: " + path + " does not exist");
  h5::Handle file = h5::open_file(path);
  System s;
  s.material = engine.material;
  s.law = engine.law;
  try {
    const bool is_run = h5::exists(file, "final");
    h5::Handle group = is_run ? h5::open_group(file, "final") : h5::Handle();
    const hid_t where = is_run ? group.id() : file.id();
    const bool full = read_state(where, s);
    s.dt = engine.timestep.resolve(s.material, s.particles.min_radius());
    const double skin = engine.neighbor.skin(s.particles);
    // A saved list with the same skin continues exactly; otherwise rebuild
    // (history carries over) and evaluate forces without advancing history.
    const bool exact = full && s.neighbors.skin == skin;
    s.neighbors.skin = skin;
    s.initialize(exact);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return s;
}

std::uint64_t state_digest(const System& s) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a, 64 bits
  const auto add = [&](const void* data, std::size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ b[k]) * 1099511628211ULL;
  };
  add(s.cell.h().data(), 9 * sizeof(double));
  const Particles& p = s.particles;
  add(p.radius.data(), p.size() * sizeof(double));
  for (const std::vector<Vec3>* v : {&p.s, &p.u, &p.omega})
    for (const Vec3& x : *v) add(x.data(), 3 * sizeof(double));
  return h;
}

}  // namespace qs
