#include "quicksand/files/sample.hpp"

#include <cmath>
#include <filesystem>

#include "quicksand/contact/law.hpp"
#include "quicksand/io/atomic_file.hpp"
#include "quicksand/io/checksum.hpp"
#include "quicksand/config/run_config.hpp"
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

// The contact history the pipeline keeps for every tangential law.
const HistoryField kPipelineHistory[] = {
    {"tangential_force", HistoryField::Kind::vector, offsetof(ContactState, tangential_force), "N"},
    {"normal_force_prev", HistoryField::Kind::scalar, offsetof(ContactState, normal_force_prev), "N"},
    {"sliding", HistoryField::Kind::small_int, offsetof(ContactState, sliding), "1"},
};

template <class F>
void for_tangential_history(const ContactModel& model, F&& f) {
  model.visit([&](auto, auto, auto tangential) {
    for (const HistoryField& field : decltype(tangential)::type::history) f(field);
  });
}

template <class T>
T& field_of(ContactState& c, const HistoryField& f) {
  return *reinterpret_cast<T*>(reinterpret_cast<char*>(&c) + f.offset);
}
template <class T>
const T& field_of(const ContactState& c, const HistoryField& f) {
  return *reinterpret_cast<const T*>(reinterpret_cast<const char*>(&c) + f.offset);
}

void write_history(hid_t g, const HistoryField& f, const std::vector<ContactState>& states) {
  const std::size_t m = states.size();
  switch (f.kind) {
    case HistoryField::Kind::vector: {
      std::vector<Vec3> v(m);
      for (std::size_t c = 0; c < m; ++c) v[c] = field_of<Vec3>(states[c], f);
      h5::write_vec3s(g, f.name, v, f.units);
      break;
    }
    case HistoryField::Kind::scalar: {
      const auto v = flatten(m, [&](std::size_t c) { return field_of<double>(states[c], f); });
      h5::write_doubles(g, f.name, v.data(), {m}, f.units);
      break;
    }
    case HistoryField::Kind::small_int: {
      std::vector<std::int8_t> v(m);
      for (std::size_t c = 0; c < m; ++c) v[c] = field_of<std::int8_t>(states[c], f);
      h5::write_int8s(g, f.name, v.data(), {m}, f.units);
      break;
    }
  }
}

// Reads a history field into the states, checked (a small integer: 0, 1 or 2).
void read_history(hid_t group, const HistoryField& f, std::vector<ContactState>& states) {
  const std::size_t m = states.size();
  const std::string name = std::string("contacts/") + f.name;
  switch (f.kind) {
    case HistoryField::Kind::vector: {
      const auto v = h5::read_vec3s(group, name, m);
      for (std::size_t c = 0; c < m; ++c) field_of<Vec3>(states[c], f) = v[c];
      break;
    }
    case HistoryField::Kind::scalar: {
      const auto v = h5::read_doubles(group, name, {m});
      for (std::size_t c = 0; c < m; ++c) field_of<double>(states[c], f) = v[c];
      break;
    }
    case HistoryField::Kind::small_int: {
      const auto v = h5::read_int8s(group, name, {m});
      for (std::size_t c = 0; c < m; ++c) {
        if (v[c] < 0 || v[c] > 2) throw Error("sample: " + name + " row " + std::to_string(c) + " is not 0, 1 or 2");
        field_of<std::int8_t>(states[c], f) = v[c];
      }
      break;
    }
  }
}

}  // namespace

void write_state(hid_t group, const System& s, const std::string& config_text) {
  const PairResults& results = s.pair_results();  // (a complete state only)
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  {
    h5::Handle g = h5::create_group(group, "cell");
    h5::write_mat3(g, "h", s.cell.h(), "m");
    h5::write_mat3(g, "velocity_gradient", s.cell.velocity_gradient(), "1/s");
  }
  {
    h5::Handle g = h5::create_group(group, "particles");
    std::vector<Vec3> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = s.cell.to_cartesian(p.s[i]);
    h5::write_vec3s(g, "position", x, "m");
    h5::write_doubles(g, "radius", p.radius.data(), {n}, "m");
    h5::write_vec3s(g, "velocity", p.u, "m/s");
    h5::write_vec3s(g, "angular_velocity", p.omega, "rad/s");
    // Exact continuation: the fractional positions and last forces themselves.
    h5::write_vec3s(g, "fractional_position", p.s, "1");
    h5::write_vec3s(g, "force", p.force, "N");
    h5::write_vec3s(g, "torque", p.torque, "N m");
  }
  {
    const NeighborList& nl = s.neighbors;
    const std::size_t m = nl.size();
    h5::Handle g = h5::create_group(group, "contacts");
    std::vector<std::int64_t> pairs(2 * m), shift(3 * m);
    std::vector<std::int8_t> touching(m);
    for (std::size_t c = 0; c < m; ++c) {
      pairs[2 * c] = nl.first[c];
      pairs[2 * c + 1] = nl.second[c];
      for (int a = 0; a < 3; ++a) shift[3 * c + a] = nl.shift[c][a];
      touching[c] = static_cast<std::int8_t>(nl.touching[c]);
    }
    h5::write_int64s(g, "pairs", pairs.data(), {m, 2}, "1");
    h5::write_int64s(g, "shift", shift.data(), {m, 3}, "1");
    h5::write_int8s(g, "touching", touching.data(), {m}, "1");
    // The history every tangential law keeps, then the law's own.
    for (const HistoryField& field : kPipelineHistory) write_history(g, field, nl.state);
    for_tangential_history(s.contact, [&](const HistoryField& field) { write_history(g, field, nl.state); });
    h5::write_vec3s(g, "force", results.force, "N");
    std::vector<Vec3> normal(m);
    for (std::size_t c = 0; c < m; ++c) normal[c] = s.contact_normal(c);
    h5::write_vec3s(g, "normal", normal, "1");
    h5::write_doubles(g, "overlap", results.overlap.data(), {m}, "m");
    h5::write_vec3s(g, "moment", results.moment, "N m");
    h5::write_attr(g, "skin", nl.skin);
    h5::write_vec3s(g, "reference_position", nl.reference_positions(), "1");
    h5::write_mat3(g, "reference_h", nl.reference_h(), "m");
  }
  const Vec3 principal = principal_values(contact_stress(s));
  h5::write_attr(group, "porosity", porosity(s));
  h5::write_attr(group, "mean_stress", mean_stress(principal));
  h5::write_attr(group, "config", config_text);
  h5::write_attr(group, "engine_version", std::string(engine_version()));
  h5::write_attr(group, "engine_build", engine_build());
  h5::write_attr(group, "tangential_law", std::string(s.contact.tangential_name()));
  h5::write_attr(group, "normal_law", std::string(s.contact.normal_name()));
  h5::write_attr(group, "damping_law", std::string(s.contact.damping_name()));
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
  s.pending_half_kick = 0.0;  // (the velocities are the file's)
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
    touching_now[c] = touching[c] != 0;
  }
  // The pipeline's history, then the law's own: a sample written with the
  // same law must hold all of it; one written with another law gives this
  // law a fresh start where it did not keep the same fields.
  for (const HistoryField& field : kPipelineHistory) read_history(group, field, st);
  const std::string written_by =
      h5::has_attr(group, "tangential_law") ? h5::read_attr_string(group, "tangential_law") : "";
  for_tangential_history(s.contact, [&](const HistoryField& field) {
    if (written_by == s.contact.tangential_name() || h5::exists(group, std::string("contacts/") + field.name))
      read_history(group, field, st);
  });
  for (ContactState& c : st) c.sliding = c.sliding != 0;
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
  PairResults& results = s.restored_pair_results();
  results.force = h5::read_vec3s(group, "contacts/force", m);
  h5::read_vec3s(group, "contacts/normal", m);  // checked; the engine recomputes normals from the positions
  results.overlap = h5::read_doubles(group, "contacts/overlap", {m});
  results.moment = h5::read_vec3s(group, "contacts/moment", m);
  p.force = h5::read_vec3s(group, "particles/force", n);
  p.torque = h5::read_vec3s(group, "particles/torque", n);
  const auto reference = h5::read_vec3s(group, "contacts/reference_position", n);
  for (std::size_t i = 0; i < n; ++i)
    if (!inside_cell(reference[i]))
      throw Error("sample: contacts/reference_position row " + std::to_string(i) + " lies outside the cell");
  nl.set_reference(reference, read_cell(group, "contacts/reference_h").h());
  return true;
}

System load_sample(const std::string& path, const EngineSettings& engine, Stepper& stepper, bool verify) {
  if (!std::filesystem::exists(path)) throw Error("sample: " + path + " does not exist");
  require_regular_input(path, "sample");  // (opening a FIFO would block)
  h5::Handle file = h5::open_file(path);
  if (verify) {
    try {
      verify_checksum(file);
    } catch (const Error& e) {
      throw Error("sample: " + path + ": " + e.what());
    }
  }
  System s;
  s.material = engine.material;
  s.contact = engine.contact;
  try {
    const bool is_run = h5::exists(file, "final");
    h5::Handle group = is_run ? h5::open_group(file, "final") : h5::Handle();
    const hid_t where = is_run ? group.id() : file.id();
    const bool full = read_state(where, s);
    s.timestep = engine.timestep;
    s.dt = engine.timestep.resolve(s.material, s.particles.min_radius());
    const double skin = engine.neighbor.skin(s.particles);
    // A saved list with the same skin continues exactly; otherwise rebuild
    // (history carries over) and evaluate forces without advancing history.
    const bool exact = full && s.neighbors.skin == skin;
    s.neighbors.skin = skin;
    stepper.initialize(s, exact);
    if (s.timestep.adaptive()) s.adapt_time_step();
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
