#include "quicksand/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numeric>

namespace qs {

namespace {
// Layouts are numbered across all lists, so that a number names one list's
// pairs (and its copies') in the whole process.
std::uint64_t new_layout() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}
}  // namespace

bool NeighborList::PairKey::operator<(const PairKey& o) const {
  return j != o.j ? j < o.j : k < o.k;
}

long NeighborList::find(std::uint32_t i, std::uint32_t j, const ImageShift& k) const {
  std::size_t lo = 0, hi = size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    const bool before = first[mid] != i ? first[mid] < i : PairKey{second[mid], shift[mid]} < PairKey{j, k};
    if (before)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo < size() && first[lo] == i && second[lo] == j && shift[lo] == k ? static_cast<long>(lo) : -1;
}

void NeighborList::build(Particles& p, const Cell& cell) {
  const std::size_t n = p.size();
  max_radius_ = n ? p.max_radius() : 0.0;
  const double cutoff = 2.0 * max_radius_ + skin;
  const Vec3 widths = cell.face_distances();
  for (int a = 0; a < 3; ++a)
    if (widths[a] < 2.0 * cutoff)
      throw Error("cell: too small for the interaction range (face distance " +
                  std::to_string(widths[a]) + " m < 2 x " + std::to_string(cutoff) + " m)");
  wrap_positions(p);
  index_old_pairs(n);
  const BinGrid grid = bin_particles(p, widths, cutoff);
  const Mat3& h = cell.h();
  clear_new_list(n);
  for (std::size_t i = 0; i < n; ++i) {
    find_neighbours(p, h, grid, i);
    append_pairs(i);
  }
  BuildScratch& w = scratch_;
  carry_states_over(w.source);
  first.swap(w.first);
  second.swap(w.second);
  shift.swap(w.shift);
  touching.swap(w.touching);
  layout = new_layout();
  set_reference(p.s, h);
  refresh(p, cell);
  ++builds;
}

// Wrap positions into [0,1); remember the integer wraps to re-key old pairs.
void NeighborList::wrap_positions(Particles& p) {
  const std::size_t n = p.size();
  std::vector<Vec3i>& wrap = scratch_.wrap;
  wrap.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.s[i].allFinite() || p.s[i].cwiseAbs().maxCoeff() > 1e6)
      throw Error("simulation: particle " + std::to_string(i) +
                  " has a non-finite or runaway position (unstable: time step too large?)");
    for (int a = 0; a < 3; ++a) {
      const double w = std::floor(p.s[i][a]);
      wrap[i][a] = static_cast<int>(w);
      if (w != 0.0) p.s[i][a] -= w;
      if (p.s[i][a] >= 1.0) p.s[i][a] = 0.0;  // -tiny + 1 rounds to 1
    }
  }
}

// Old pairs of each particle (the list is sorted by first particle).
void NeighborList::index_old_pairs(std::size_t n) {
  std::vector<std::uint32_t>& old_offset = scratch_.old_offset;
  old_offset.assign(n + 1, 0);
  for (std::uint32_t i : first) ++old_offset[i + 1];
  std::partial_sum(old_offset.begin(), old_offset.end(), old_offset.begin());
}

// Cell list in fractional coordinates: bins at least `cutoff` wide.
// The bin count is capped (tiny particles in a huge cell would ask for
// more bins than memory holds); larger bins only mean more candidate
// pairs, the list itself (sorted per particle) does not depend on them.
NeighborList::BinGrid NeighborList::bin_particles(const Particles& p, const Vec3& widths, double cutoff) {
  const std::size_t n = p.size();
  const double max_bins = std::max(4096.0, 32.0 * static_cast<double>(n));
  std::array<double, 3> fit;
  for (int a = 0; a < 3; ++a) fit[a] = std::min(1.0e6, std::floor(widths[a] / cutoff));
  while (fit[0] * fit[1] * fit[2] > max_bins) {
    const int a = static_cast<int>(std::max_element(fit.begin(), fit.end()) - fit.begin());
    fit[a] = std::floor(0.5 * fit[a]);
  }
  BinGrid grid;
  std::array<int, 3>& nb = grid.nb;
  for (int a = 0; a < 3; ++a) {
    nb[a] = std::max(1, static_cast<int>(fit[a]));
    if (nb[a] < 3) nb[a] = 1;
  }
  const std::size_t nbins = static_cast<std::size_t>(nb[0]) * nb[1] * nb[2];
  BuildScratch& w = scratch_;
  std::vector<std::uint32_t>&bin_start = w.bin_start, &bin_members = w.bin_members;
  bin_start.assign(nbins + 1, 0);
  bin_members.resize(n);
  std::vector<std::uint32_t>& particle_bin = w.particle_bin;
  particle_bin.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = grid.bin_of(p.s[i]);
    particle_bin[i] = static_cast<std::uint32_t>(grid.index(b[0], b[1], b[2]));
    ++bin_start[particle_bin[i] + 1];
  }
  std::partial_sum(bin_start.begin(), bin_start.end(), bin_start.begin());
  w.fill.assign(bin_start.begin(), bin_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) bin_members[w.fill[particle_bin[i]]++] = static_cast<std::uint32_t>(i);
  return grid;
}

// The new list empty, with room for it to grow by n pairs, allocated only
// when less than n / 2 is left (the list's size drifts a little from build
// to build).
void NeighborList::clear_new_list(std::size_t n) {
  BuildScratch& w = scratch_;
  w.first.clear();
  w.second.clear();
  w.shift.clear();
  w.touching.clear();
  w.source.clear();  // each new pair's old index, or kNew
  if (w.first.capacity() < first.size() + n / 2) {
    w.first.reserve(first.size() + n);
    w.second.reserve(first.size() + n);
    w.shift.reserve(first.size() + n);
    w.touching.reserve(first.size() + n);
    w.source.reserve(first.size() + n);
  }
}

// The pairs (i, j > i) within reach, sorted, into scratch_.found. The
// particle's neighbour bins along each axis: the bin and the two beside it,
// or the one bin of an axis that has only one. Along z the bins of one
// (x, y) column are consecutive in bin_members, so the three z bins are one
// range (two where the column wraps): 9-18 ranges per particle instead of
// 27 bins.
void NeighborList::find_neighbours(const Particles& p, const Mat3& h, const BinGrid& grid, std::size_t i) {
  const std::array<int, 3>& nb = grid.nb;
  std::array<int, 3> reach_bins;  // neighbour bins on each side along each axis
  for (int a = 0; a < 3; ++a) reach_bins[a] = nb[a] == 1 ? 0 : 1;
  const std::vector<std::uint32_t>&bin_start = scratch_.bin_start, &bin_members = scratch_.bin_members;
  std::vector<PairKey>& found = scratch_.found;
  // The pairs (i, j > i) within reach among bin_members[from, to).
  const auto search = [&](std::uint32_t from, std::uint32_t to) {
    for (std::uint32_t m = from; m < to; ++m) {
      const std::uint32_t j = bin_members[m];
      if (j <= i) continue;
      Vec3 ds = p.s[j] - p.s[i];
      Vec3i k;
      for (int a = 0; a < 3; ++a) k[a] = -static_cast<int>(std::nearbyint(ds[a]));
      const Vec3 d = h * (ds + k.cast<double>());
      const double reach = p.radius[i] + p.radius[j] + skin;
      if (d.squaredNorm() < reach * reach) found.push_back(PairKey{j, ImageShift(k)});
    }
  };
  const auto b = grid.bin_of(p.s[i]);
  found.clear();
  for (int dx = -reach_bins[0]; dx <= reach_bins[0]; ++dx)
    for (int dy = -reach_bins[1]; dy <= reach_bins[1]; ++dy) {
      const int x = (b[0] + dx + nb[0]) % nb[0], y = (b[1] + dy + nb[1]) % nb[1];
      const std::size_t column = grid.index(x, y, 0);
      if (nb[2] == 1) {
        search(bin_start[column], bin_start[column + 1]);
      } else if (b[2] == 0) {  // z bins nb-1, 0, 1
        search(bin_start[column + nb[2] - 1], bin_start[column + nb[2]]);
        search(bin_start[column], bin_start[column + 2]);
      } else if (b[2] == nb[2] - 1) {  // z bins nb-2, nb-1, 0
        search(bin_start[column + nb[2] - 2], bin_start[column + nb[2]]);
        search(bin_start[column], bin_start[column + 1]);
      } else {
        search(bin_start[column + b[2] - 1], bin_start[column + b[2] + 2]);
      }
    }
  std::sort(found.begin(), found.end());
}

// Particle i's pairs found onto the new list, each with the old list's
// index of the same pair (its shift re-keyed to the wraps), or kNew.
void NeighborList::append_pairs(std::size_t i) {
  BuildScratch& w = scratch_;
  for (const PairKey& key : w.found) {
    std::uint32_t from = kNew;
    const Vec3i was = key.k.vector() - w.wrap[key.j] + w.wrap[i];
    for (std::uint32_t m = w.old_offset[i]; m < w.old_offset[i + 1]; ++m)
      if (second[m] == key.j && shift[m].vector() == was) {
        from = m;
        break;
      }
    w.first.push_back(static_cast<std::uint32_t>(i));
    w.second.push_back(key.j);
    w.shift.push_back(key.k);
    w.touching.push_back(from == kNew ? 0 : touching[from]);
    w.source.push_back(from);
  }
}

// The contact states move to the new pairs within their own array: a second
// copy of the largest per-pair array was a quarter of the peak memory of a
// large sample. A pair kept from the old list keeps its rank among the
// kept pairs (both lists are sorted by (i, j, shift), and a wrap adds the
// same integers to all shifts of a pair), so sources rise with the new index:
// the states that move down are moved in ascending order, those that move
// up (and the fresh ones) in descending order, and none is overwritten
// before it has moved.
void NeighborList::carry_states_over(const std::vector<std::uint32_t>& source) {
  const std::size_t m = source.size();
  if (m > state.capacity()) state.reserve(m + m / 32);  // (resize alone would double it)
  if (m > state.size()) state.resize(m);
  std::uint32_t last = 0;
  for (std::size_t x = 0; x < m; ++x) {
    if (source[x] == kNew) continue;
    if (x > 0 && source[x] < last) throw Error("neighbour list: pairs out of order in a rebuild (internal error)");
    last = source[x];
    if (source[x] > x) state[x] = state[source[x]];
  }
  for (std::size_t x = m; x-- > 0;) {
    if (source[x] == kNew)
      state[x] = ContactState{};
    else if (source[x] < x)
      state[x] = state[source[x]];
  }
  state.resize(m);
}

void NeighborList::restore(const Particles& p, const Cell& cell, std::vector<std::uint32_t> i,
                           std::vector<std::uint32_t> j, std::vector<ImageShift> k,
                           std::vector<ContactState> states, std::vector<std::uint8_t> touching_now) {
  first = std::move(i);
  second = std::move(j);
  shift = std::move(k);
  state = std::move(states);
  touching = std::move(touching_now);
  layout = new_layout();
  max_radius_ = p.size() ? p.max_radius() : 0.0;
  set_reference(p.s, cell.h());
  refresh(p, cell);
}

NeighborList::Due NeighborList::due_after(double since_build2, double since_refresh2, const Cell& cell) const {
  // A pair outside the list was at least 2 r_max + skin apart (in reach terms);
  // it can close the skin by fluctuation displacements (2 max|h ds|) and by the
  // affine stretch of the cell since the build (|F - I| times the distance).
  // The same for a pair that is not a candidate, with the margin for the skin.
  const Mat3& h = cell.h();
  const double reach = 2.0 * max_radius_ + skin;
  const double stretch_build = (h * h_build_inverse_ - Mat3::Identity()).norm();
  if (2.0 * std::sqrt(since_build2) + stretch_build * reach >= skin) return Due::rebuild;
  const double stretch_refresh = (h * h_refresh_inverse_ - Mat3::Identity()).norm();
  if (2.0 * std::sqrt(since_refresh2) + stretch_refresh * reach >= refresh_gap_) return Due::refresh;
  return Due::nothing;
}

void NeighborList::refresh(const Particles& p, const Cell& cell) {
  const Mat3& h = cell.h();
  const double gap = margin();
  // Without a branch: whether a pair stays a candidate is a coin toss from
  // pair to pair (~3 in 4 do), and a mispredicted branch per pair was most
  // of a refresh.
  candidates.resize(first.size());
  std::size_t kept = 0;
  for (std::size_t c = 0; c < first.size(); ++c) {
    const std::uint32_t i = first[c], j = second[c];
    const double reach = p.radius[i] + p.radius[j] + gap;
    const Vec3 d = h * (p.s[j] + shift[c].vector().cast<double>() - p.s[i]);
    candidates[kept] = static_cast<std::uint32_t>(c);
    kept += static_cast<std::size_t>(touching[c] != 0) | static_cast<std::size_t>(d.squaredNorm() < reach * reach);
  }
  candidates.resize(kept);
  candidate_first.resize(candidates.size());
  candidate_second.resize(candidates.size());
  candidate_shift.resize(candidates.size());
  for (std::size_t x = 0; x < candidates.size(); ++x) {
    candidate_first[x] = first[candidates[x]];
    candidate_second[x] = second[candidates[x]];
    candidate_shift[x] = shift[candidates[x]];
  }
  s_refresh_ = p.s;
  refresh_gap_ = gap;
  h_refresh_inverse_ = h.inverse();
  ++refreshes;
}

}  // namespace qs
