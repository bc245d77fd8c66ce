// Snapshots of the particle and contact state at chosen strains, stored in
// run files under /snapshots/NNNNN (layout: docs/file_formats.md), for
// ParaView (through the XDMF sidecar the analysis writes) and force-chain
// pictures.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "quicksand/io/hdf5.hpp"
#include "quicksand/types.hpp"

namespace qs {

class System;

struct Snapshot {
  std::int64_t step = 0;
  double time = 0.0, eps_dev = 0.0, RF = 0.0;
  Mat3 h = Mat3::Identity();
  std::vector<Vec3> position, velocity, angular_velocity;  // positions wrapped into the cell
  std::vector<double> radius;
  std::vector<std::int64_t> pairs;  // C x 2
  std::vector<Vec3> branch;         // centre of i to centre of j's image
  std::vector<double> normal_force;
  std::vector<Vec3> tangential_force;  // on i
  std::vector<std::int8_t> sliding;
};

// Group name of the k-th snapshot under /snapshots: 00000, 00001, ...
std::string snapshot_name(std::size_t k);

Snapshot take_snapshot(const System& s, double eps_dev, double rf);
void write_snapshot(hid_t parent, const std::string& name, const Snapshot& snap);
Snapshot read_snapshot(hid_t group);

}  // namespace qs
