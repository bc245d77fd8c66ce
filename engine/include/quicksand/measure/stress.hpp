// Ensemble-average stress of the contact set (Gong 2015 eq. 1; Christoffersen,
// Mehrabadi & Nemat-Nasser 1981), compression positive:
//   sigma_ij = (1/V) sum_c (R1 + R2) (N n_i n_j + T n_i t_j)
// n from particle 1 to 2, N n + T t the force on particle 2.
#pragma once
#include "quicksand/types.hpp"

namespace qs {

class System;

Mat3 contact_stress(const System& system);
// Estimate of the packing's constrained modulus, sum_c k_n (R1+R2)^2 / (5 V),
// used to scale the stress servo.
double contact_modulus(const System& system);

Vec3 principal_values(const Mat3& stress);  // of the symmetric part, descending
double mean_contact_stress(const System& system);  // p' of contact_stress
double mean_stress(const Vec3& principal);
double deviatoric_stress(const Vec3& principal);  // q

}  // namespace qs
