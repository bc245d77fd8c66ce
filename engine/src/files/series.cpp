#include "quicksand/files/series.hpp"

namespace qs {

void Series::set_extra_columns(std::vector<SeriesColumn> columns) {
  if (size() == 0) {
    extra_columns = std::move(columns);
    extra.assign(extra_columns.size(), {});
    return;
  }
  const auto names = [](const std::vector<SeriesColumn>& c) {
    std::string s;
    for (const SeriesColumn& x : c) s += (s.empty() ? "" : ",") + x.name;
    return "(" + s + ")";
  };
  if (names(columns) != names(extra_columns))
    throw Error("run: the checkpoint's series has the extra columns " + names(extra_columns) +
                ", this run's loading and measurements make " + names(columns));
  extra_columns = std::move(columns);
}

void Series::append(const Observables& o, const std::vector<double>& extra_values) {
  if (extra_values.size() != extra.size())
    throw Error("internal error: a series row with " + std::to_string(extra_values.size()) + " extra values for " +
                std::to_string(extra.size()) + " columns");
  for (std::size_t k = 0; k < extra.size(); ++k) extra[k].push_back(extra_values[k]);
  step.push_back(static_cast<std::int64_t>(o.step));
  time.push_back(o.time);
  dt.push_back(o.dt);
  strain.push_back(o.strain);
  stress.push_back(o.stress);
  p.push_back(o.p);
  q.push_back(o.q);
  eps_dev.push_back(o.eps_dev);
  eps_vol.push_back(o.eps_vol);
  porosity.push_back(o.porosity);
  contacts.push_back(static_cast<std::int64_t>(o.coord.contacts));
  sliding.push_back(static_cast<std::int64_t>(o.coord.sliding));
  Z.push_back(o.coord.Z);
  Z_mech.push_back(o.coord.Z_mech);
  f_sliding.push_back(o.coord.f_sliding);
  RF.push_back(o.coord.RF);
  RF_mech.push_back(o.coord.RF_mech);
  kinetic_energy.push_back(o.kinetic_energy);
  unbalanced_force.push_back(o.unbalanced_force);
  inertial_number.push_back(o.inertial_number);
}

namespace {

struct Column {
  const char* name;
  const char* units;  // the dataset's units attribute
  std::vector<double> Series::*member;
};

const Column kColumns[] = {
    {"time", "s", &Series::time},
    {"dt", "s", &Series::dt},
    {"p", "Pa", &Series::p},
    {"q", "Pa", &Series::q},
    {"eps_dev", "1", &Series::eps_dev},
    {"eps_vol", "1", &Series::eps_vol},
    {"porosity", "1", &Series::porosity},
    {"Z", "1", &Series::Z},
    {"Z_mech", "1", &Series::Z_mech},
    {"f_sliding", "1", &Series::f_sliding},
    {"RF", "1", &Series::RF},
    {"RF_mech", "1", &Series::RF_mech},
    {"kinetic_energy", "J", &Series::kinetic_energy},
    {"unbalanced_force", "1", &Series::unbalanced_force},  // (a ratio of mean forces)
    {"inertial_number", "1", &Series::inertial_number},
};

}  // namespace

void Series::write(hid_t group) const {
  const hsize_t n = size();
  h5::write_int64s(group, "step", step.data(), {n}, "1");
  h5::write_int64s(group, "contacts", contacts.data(), {n}, "1");
  h5::write_int64s(group, "sliding", sliding.data(), {n}, "1");
  for (const Column& c : kColumns) h5::write_doubles(group, c.name, (this->*c.member).data(), {n}, c.units);
  h5::write_vec3s(group, "strain", strain, "1");
  std::vector<double> flat(9 * n);
  for (std::size_t k = 0; k < n; ++k)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) flat[9 * k + 3 * r + c] = stress[k](r, c);
  h5::write_doubles(group, "stress", flat.data(), {n, 3, 3}, "Pa");
  for (std::size_t k = 0; k < extra.size(); ++k)
    h5::write_doubles(group, extra_columns[k].name, extra[k].data(), {n}, extra_columns[k].units);
  if (!extra_columns.empty()) {
    std::string names;
    for (const SeriesColumn& c : extra_columns) names += (names.empty() ? "" : ",") + c.name;
    h5::write_attr(group, "extra", names);
  }
}

void Series::read(hid_t group) {
  const hsize_t n = h5::length_of(group, "step");
  step = h5::read_int64s(group, "step", {n});
  contacts = h5::read_int64s(group, "contacts", {n});
  sliding = h5::read_int64s(group, "sliding", {n});
  for (const Column& c : kColumns) this->*c.member = h5::read_doubles(group, c.name, {n});
  strain = h5::read_vec3s(group, "strain", n);
  const auto flat = h5::read_doubles(group, "stress", {n, 3, 3});
  stress.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) stress[k](r, c) = flat[9 * k + 3 * r + c];
  std::vector<std::string> names;
  if (h5::has_attr(group, "extra")) {
    const std::string list = h5::read_attr_string(group, "extra");
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t comma = list.find(',', start);
      names.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  // (Their units: set_extra_columns, from the run's loading and measurements.)
  extra_columns.clear();
  extra.clear();
  for (const std::string& name : names) {
    extra_columns.push_back({name, ""});
    extra.push_back(h5::read_doubles(group, name, {n}));
  }
}

}  // namespace qs
