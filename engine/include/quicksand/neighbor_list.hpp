// Verlet neighbour list over the periodic cell, with a skin, built from a
// cell list in fractional coordinates so it stays valid while the cell
// deforms. Each entry is a half pair (i < j) with the integer image shift k
// of j: the branch vector is d = h (s_j + k - s_i). Contact history lives in
// the list entries (one record per pair, no hash lookups in the step loop)
// and is carried over when the list is rebuilt.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "quicksand/cell.hpp"
#include "quicksand/contact/contact_state.hpp"
#include "quicksand/image_shift.hpp"
#include "quicksand/particles.hpp"

namespace qs {

class NeighborList {
 public:
  // Pairs, sorted by (i, j, shift): this order fixes the summation order.
  std::vector<std::uint32_t> first, second;
  std::vector<ImageShift> shift;
  std::vector<ContactState> state;
  std::vector<std::uint8_t> touching;  // 1 if the pair touched at the last force computation

  // The pairs that can touch before the next refresh, ascending: those that
  // touched or were within margin() of touching when the list was last
  // refreshed. The step computes only these; all others are apart and their
  // results stay zero. (Which pairs are candidates changes no result.)
  std::vector<std::uint32_t> candidates;
  // Their first, second and shift, side by side (the step reads them in order).
  std::vector<std::uint32_t> candidate_first, candidate_second;
  std::vector<ImageShift> candidate_shift;

  double skin = 0.0;
  std::uint64_t builds = 0, refreshes = 0;
  // Changes whenever the pairs are renumbered (build, restore), to a number
  // no other list in the process has had (a copy shares it with the pairs):
  // per-pair arrays kept elsewhere, for this list or another, are stale
  // unless they were made for this number.
  std::uint64_t layout = 0;

  std::size_t size() const { return first.size(); }
  // The index of pair (i, j) with j's image shift k (i < j), or -1 if the
  // list does not hold it (a binary search in the list's order).
  long find(std::uint32_t i, std::uint32_t j, const ImageShift& k) const;

  // Wrap particles into the cell, rebuild the pairs and carry history over.
  void build(Particles& p, const Cell& cell);
  // What keeps the list valid now: a rebuild when some pair not in the list
  // might have come into contact, a refresh when some pair that is not a
  // candidate might have. From the largest squared displacements
  // |h (s - s_ref)|^2 since the build and since the refresh (the step
  // measures them as it drifts the particles); valid when tracks(p).
  enum class Due { nothing, refresh, rebuild };
  Due due_after(double since_build2, double since_refresh2, const Cell& cell) const;
  bool tracks(const Particles& p) const { return s_build_.size() == p.size() && s_refresh_.size() == p.size(); }
  // Re-select the candidates from the list at the current positions.
  void refresh(const Particles& p, const Cell& cell);
  // A candidate is within this gap of touching: an eighth of the skin (the
  // reference UTC workload: 10 296 of 14 077 pairs, a refresh every ~80
  // steps; a quarter left 11 262 and ran slower, a sixteenth 9 488 and
  // refreshed twice as often for no gain).
  double margin() const { return 0.125 * skin; }
  // Recreate the list with the given pairs (e.g. from a checkpoint); the
  // build reference and the candidates are those of the current state, so
  // no rebuild is due immediately.
  void restore(const Particles& p, const Cell& cell, std::vector<std::uint32_t> i,
               std::vector<std::uint32_t> j, std::vector<ImageShift> k,
               std::vector<ContactState> states, std::vector<std::uint8_t> touching_now);

  const std::vector<Vec3>& reference_positions() const { return s_build_; }
  const Mat3& reference_h() const { return h_build_; }
  const std::vector<Vec3>& refresh_positions() const { return s_refresh_; }
  void set_reference(const std::vector<Vec3>& s, const Mat3& h) {
    s_build_ = s;
    h_build_ = h;
    h_build_inverse_ = h.inverse();
  }

 private:
  static constexpr std::uint32_t kNew = ~std::uint32_t{0};  // a pair not in the old list
  void carry_states_over(const std::vector<std::uint32_t>& source);
  // A pair as a particle's neighbour: the other particle and its image shift.
  struct PairKey {
    std::uint32_t j;
    ImageShift k;
    bool operator<(const PairKey& o) const;
  };
  // build()'s working arrays, kept with their capacity from build to build:
  // a rebuild in the step loop then touches no fresh memory (page faults,
  // slow under a hypervisor, were a third of a rebuild's time). The pair arrays here are the
  // previous list's, swapped out: the next build writes its list into them
  // (all but the contact states, which move within their own array).
  struct BuildScratch {
    std::vector<Vec3i> wrap;
    std::vector<std::uint32_t> old_offset, bin_start, bin_members, fill, source;
    std::vector<std::uint32_t> particle_bin;
    std::vector<PairKey> found;
    std::vector<std::uint32_t> first, second;
    std::vector<ImageShift> shift;
    std::vector<std::uint8_t> touching;
  };
  BuildScratch scratch_;
  // The cell list build() searches: nb[a] bins along each axis of the
  // fractional coordinates, bin (x, y, z) at index (x nb[1] + y) nb[2] + z.
  struct BinGrid {
    std::array<int, 3> nb;
    std::array<int, 3> bin_of(const Vec3& s) const {
      std::array<int, 3> b;
      for (int a = 0; a < 3; ++a) b[a] = std::min(nb[a] - 1, static_cast<int>(s[a] * nb[a]));
      return b;
    }
    std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(x) * nb[1] + y) * nb[2] + z; }
  };
  // build()'s steps, in order (each on scratch_).
  void wrap_positions(Particles& p);
  void index_old_pairs(std::size_t n);
  BinGrid bin_particles(const Particles& p, const Vec3& widths, double cutoff);
  void clear_new_list(std::size_t n);
  void find_neighbours(const Particles& p, const Mat3& h, const BinGrid& grid, std::size_t i);
  void append_pairs(std::size_t i);
  std::vector<Vec3> s_build_, s_refresh_;
  Mat3 h_build_ = Mat3::Identity();
  Mat3 h_build_inverse_ = Mat3::Identity(), h_refresh_inverse_ = Mat3::Identity();
  double max_radius_ = 0.0;
  double refresh_gap_ = 0.0;  // the margin the candidates were chosen with
};

}  // namespace qs
