// Measurement "fabric": the contact-normal fabric tensor phi = <n n> over
// the touching pairs (Satake's; trace 1), its three diagonal entries in the
// cell's axes, and the deviatoric fabric a_d = (15/2) sqrt(3/2 phi':phi'),
// phi' = phi - I/3: 0 for isotropic normals, 15/2 for all normals along one
// axis, and (15/2)(phi_11 - phi_33) = the usual a_c of axisymmetric fabrics
// with the second-order Fourier density E(n) = (1 + a_ij n_i n_j) / (4 pi).
// In a liquefying sample the anisotropy the structure keeps as p' falls is
// the fabric it re-forms from.
#pragma once
#include "quicksand/measure/measurement.hpp"
#include "quicksand/types.hpp"

namespace qs {

// phi of the touching pairs (zero without contacts).
Mat3 fabric_tensor(const System& system);
double deviatoric_fabric(const Mat3& phi);

class FabricMeasurement final : public Measurement {
 public:
  static constexpr const char* name = "fabric";
  static constexpr const char* description =
      "contact-normal fabric phi = <n n>: columns fabric_11, fabric_22, fabric_33, fabric_anisotropy (a_d)";
  std::vector<SeriesColumn> columns() const override;
  std::vector<double> values(const System& system) const override;
};

}  // namespace qs
