// Tangential law "cundall_strack": Cundall & Strack's (1979) linear
// tangential spring, dT = k_t d(delta_t) with a constant k_t (N/m,
// contact.cundall_strack.stiffness), capped by Coulomb |T| <= mu N: with the
// linear normal law, LAMMPS's pair gran/hooke/history.
#pragma once
#include <array>

#include "quicksand/contact/history_block.hpp"
#include "quicksand/contact/law.hpp"
#include "quicksand/contact/tangential/coulomb_spring.hpp"
#include "quicksand/material.hpp"

namespace qs {

class JsonReader;

struct CundallStrack {
  static constexpr const char* name = "cundall_strack";
  static constexpr const char* description =
      "linear spring (Cundall & Strack 1979): dT = k_t d(delta_t), k_t = contact.cundall_strack.stiffness (N/m)";
  struct Settings {
    double stiffness = 0.0;  // k_t, N/m
  };
  static Settings read(JsonReader& keys);
  struct Params {
    double k = 0.0;
  };
  static Params params(const Material&, const Settings& s) { return {s.stiffness}; }
  static constexpr std::array<HistoryField, 0> history{};

  static double stiffness(const Params& p, double) { return p.k; }
  static void update(HistoryBlock& b, std::size_t n, double friction) { coulomb_spring_update(b, n, friction); }
  static void update(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                     double friction) {
    update_one<CundallStrack>(c, dtan, normal_force, shear_stiffness, friction);
  }
};

}  // namespace qs
