// Tangential law "mindlin_noslip": the incremental Mindlin "no-slip" law
// (Mindlin 1949; as in YADE's HertzMindlin and LIGGGHTS' tangential history):
// dT = k_t d(delta_t), k_t = 8 G* a, capped by Coulomb |T| <= mu N,
// 1/G* = sum (2 - nu_i)/G_i from the material.
//
// A tangential law gives the tangential stiffness of a contact of radius a
// (what the damping law scales too) and updates the block's tangential
// forces from their displacement increments; `history` lists the contact
// history it keeps beyond the pipeline's own (the elastic tangential force,
// the previous normal force and the sliding flag, which every law keeps).
#pragma once
#include <array>

#include "quicksand/contact/history_block.hpp"
#include "quicksand/contact/law.hpp"
#include "quicksand/contact/tangential/coulomb_spring.hpp"
#include "quicksand/material.hpp"

namespace qs {

class JsonReader;

struct MindlinNoSlip {
  static constexpr const char* name = "mindlin_noslip";
  static constexpr const char* description =
      "incremental no-slip Mindlin (1949): dT = 8 G* a d(delta_t), |T| <= mu N";
  using Settings = NoSettings;
  static Settings read(JsonReader&) { return {}; }
  struct Params {
    double g_eff = 0.0;  // G*
  };
  static Params params(const Material& m, const Settings&) { return {m.effective_shear_modulus()}; }
  static constexpr std::array<HistoryField, 0> history{};

  static double stiffness(const Params& p, double a) { return 8.0 * p.g_eff * a; }
  static void update(HistoryBlock& b, std::size_t n, double friction) { coulomb_spring_update(b, n, friction); }
  static void update(ContactState& c, const Vec3& dtan, double normal_force, double shear_stiffness,
                     double friction) {
    update_one<MindlinNoSlip>(c, dtan, normal_force, shear_stiffness, friction);
  }
};

}  // namespace qs
