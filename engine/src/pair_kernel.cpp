// The fast contact pipeline: the stages of contact/reference_pipeline.hpp
// over blocks of pairs, for the laws of a contact model (one instantiation
// per combination in the registry), then the forces onto the particles.
//
// Each touching contact is one long chain of dependent square roots and
// divisions, too long for the CPU to overlap two contacts. So the pairs go in
// blocks, and each stage runs over all touching contacts of a block before
// the next: within a stage consecutive contacts are independent and overlap,
// and the arithmetic stages are SIMD loops with every branch a select,
// several contacts per instruction. Every contact still sees exactly the
// operations of the pair-at-a-time pipeline in the same order, written out
// in Eigen's (cross: (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0); dot:
// (x0 y0 + x1 y1) + x2 y2): the bits depend on it.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "particle_passes.hpp"
#include "quicksand/contact/history_block.hpp"
#include "quicksand/matrix_entries.hpp"
#include "quicksand/simd_target.hpp"
#include "quicksand/stepper.hpp"
#include "quicksand/system.hpp"
#include "quicksand/team.hpp"
#if defined(QUICKSAND_SIMD_INTRINSICS)
#include <immintrin.h>
#endif

namespace qs {

namespace {

constexpr std::size_t kPrefetchAbove = 16384;  // particles (~15 MB of particle and pair data)
constexpr std::size_t kEntriesPerLine = 16;    // 4-byte list entries in a 64-byte cache line

// What the stages pass on for the touching pairs of a block, as arrays (one
// entry per touching pair) so that the arithmetic stages run as SIMD loops.
struct TouchingBlock {
  std::uint32_t c[kPairBlock], i[kPairBlock], j[kPairBlock];  // pair, first, second
  // Branch vector and its squared length.
  double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dist2[kPairBlock];
  // Gathered particle data: radii, masses, u_j - u_i, spins.
  double ri[kPairBlock], rj[kPairBlock], mi[kPairBlock], mj[kPairBlock];
  double dux[kPairBlock], duy[kPairBlock], duz[kPairBlock];
  double wix[kPairBlock], wiy[kPairBlock], wiz[kPairBlock], wjx[kPairBlock], wjy[kPairBlock], wjz[kPairBlock];
  // Unit normal, tangential relative velocity, the normal law and damping.
  double nx[kPairBlock], ny[kPairBlock], nz[kPairBlock], vtx[kPairBlock], vty[kPairBlock], vtz[kPairBlock];
  double overlap[kPairBlock], m_eff[kPairBlock], n_elastic[kPairBlock], n_total[kPairBlock];
  double kt[kPairBlock];  // the tangential law's stiffness
  // The histories (and 1 where the pair touched before).
  HistoryBlock h;
  double touched[kPairBlock];
  // The pair's force on i and n x (tangential force).
  double fx[kPairBlock], fy[kPairBlock], fz[kPairBlock], mx[kPairBlock], my[kPairBlock], mz[kPairBlock];
};

// The stages are inlined into the block's one function (as one loop body
// they were), so that the block's values stay where the compiler put them.
#define QS_STAGE __attribute__((always_inline)) inline

QUICKSAND_SIMD_BEGIN

// x projected into the plane normal to n, then turned by `twist` about n
// (x - (x.n) n, plus twist n x that), in Eigen's order; also its norm.
inline void project_and_twist(double nx, double ny, double nz, double twist, double x0, double x1, double x2,
                              double& r0, double& r1, double& r2, double& norm) {
  const double x_n = (x0 * nx + x1 * ny) + x2 * nz;
  const double p0 = x0 - x_n * nx, p1 = x1 - x_n * ny, p2 = x2 - x_n * nz;
  r0 = p0 + twist * (ny * p2 - nz * p1);
  r1 = p1 + twist * (nz * p0 - nx * p2);
  r2 = p2 + twist * (nx * p1 - ny * p0);
  norm = std::sqrt((r0 * r0 + r1 * r1) + r2 * r2);
}

// The pipeline of one thread's blocks, with the laws' parameters derived
// once and everything the stages read.
template <class Normal, class Damping, class Tangential>
class BlockPipeline {
  static constexpr bool kBranch = keeps_branch_memory<Tangential>;

 public:
  BlockPipeline(System& s, PairResults& r, const ThreadPlan& plan, std::vector<Vec3>& partial_force,
                std::vector<Vec3>& partial_torque, double history_dt, bool pair_results)
      : p_(s.particles), nl_(s.neighbors), r_(r), plan_(plan), partial_force_(partial_force),
        partial_torque_(partial_torque), normal_(Normal::params(s.material, s.contact.settings<Normal>())),
        damping_(Damping::params(s.material, s.contact.settings<Damping>())),
        tangential_(Tangential::params(s.material, s.contact.settings<Tangential>())), mu_(s.material.friction),
        history_dt_(history_dt), pair_results_(pair_results), h_(s.cell.h()), l_(s.cell.velocity_gradient()),
        // A large sample is not in cache. While a block computes, the pair
        // kernel fetches what the next blocks read: the second particles of
        // the next block's pairs (a scattered load), with the lines their
        // force and torque will be added to and their thread-plan slots (if
        // any particle is shared); and the list entries two blocks ahead,
        // whose four streams advance too slowly (a line per 16 candidates)
        // for the hardware prefetcher. (A sample that fits in cache runs
        // slower with the extra instructions.)
        prefetch_(s.particles.size() > kPrefetchAbove), any_shared_(!plan.shared_particle.empty()) {}

  // Candidates [x_begin, x_end) of the list (NeighborList::candidates).
  void run(std::size_t x_begin, std::size_t x_end, bool planned, std::size_t tid) {
    TouchingBlock t;
    std::uint32_t apart[kPairBlock];
    std::size_t k_apart = 0;
    if (prefetch_) prefetch_ahead(x_begin, x_end);
    const std::size_t k = select_touching(x_begin, x_end, t, apart, k_apart);
    if (prefetch_) prefetch_records(t, k);
    forget_apart(apart, k_apart);
    gather_particles(t, k);
    normal_stage(t, k);
    load_histories(t, k);
    rotate_histories(t, k);
    Tangential::update(t.h, k, mu_);  // (the law's own SIMD loops)
    tangential_damping(t, k);
    store(t, k, planned);
    if (planned) sum_onto_particles(t, k, tid);
  }

 private:
  // A particle's slot in the plan's partial sums (none without shared
  // particles, one thread: the slots are not read then).
  std::uint32_t slot_of(std::uint32_t x) const { return any_shared_ ? plan_.slot[x] : ThreadPlan::kNotShared; }

  QS_STAGE void prefetch_ahead(std::size_t x_begin, std::size_t x_end) const {
    const std::uint32_t* candidate = nl_.candidates.data();
    const std::size_t candidates = nl_.candidates.size();
    for (std::size_t x = x_begin + 2 * kPairBlock; x < x_end + 2 * kPairBlock && x < candidates; x += kEntriesPerLine) {
      __builtin_prefetch(&candidate[x]);
      __builtin_prefetch(&nl_.candidate_first[x]);
      __builtin_prefetch(&nl_.candidate_second[x]);
      __builtin_prefetch(&nl_.candidate_shift[x]);
    }
    for (std::size_t x = x_begin + kPairBlock; x < x_end + kPairBlock && x < candidates; ++x) {
      const std::uint32_t ahead = nl_.candidate_second[x];
      __builtin_prefetch(&p_.s[ahead]);
      __builtin_prefetch(&p_.radius[ahead]);
      __builtin_prefetch(&p_.u[ahead]);
      __builtin_prefetch(&p_.omega[ahead]);
      __builtin_prefetch(&p_.mass[ahead]);
      __builtin_prefetch(&p_.force[ahead], 1);
      __builtin_prefetch(&p_.torque[ahead], 1);
      if (any_shared_) __builtin_prefetch(&plan_.slot[ahead]);
    }
  }

  // Geometry: the branch vectors d = h (s_j + k - s_i) of the candidates (a
  // SIMD loop), then the pairs sorted into touching and apart without a
  // branch (touching or not is a coin toss from pair to pair, and a
  // mispredicted branch per pair cost more than the rest of this stage).
  // Returns the number touching.
  QS_STAGE std::size_t select_touching(std::size_t x_begin, std::size_t x_end, TouchingBlock& t, std::uint32_t* apart,
                              std::size_t& k_apart) const {
    const std::uint32_t* candidate = nl_.candidates.data();
    const std::size_t pairs = x_end - x_begin;
    const double* s_all = p_.s.data()->data();
    const ImageShift* shift_all = nl_.candidate_shift.data() + x_begin;
    const std::uint32_t* first_all = nl_.candidate_first.data() + x_begin;
    const std::uint32_t* second_all = nl_.candidate_second.data() + x_begin;
    const double* radius = p_.radius.data();
    const MatrixEntries h = h_;
    double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dist2[kPairBlock], touching[kPairBlock];
#pragma omp simd
    for (std::size_t q = 0; q < pairs; ++q) {
      const std::size_t i = first_all[q], j = second_all[q];
      const std::uint32_t image = shift_all[q].code();
      const double x0 = (s_all[3 * j] + ImageShift::component(image, 0)) - s_all[3 * i];
      const double x1 = (s_all[3 * j + 1] + ImageShift::component(image, 1)) - s_all[3 * i + 1];
      const double x2 = (s_all[3 * j + 2] + ImageShift::component(image, 2)) - s_all[3 * i + 2];
      double d0, d1, d2;
      h.apply(x0, x1, x2, d0, d1, d2);
      const double rsum = radius[i] + radius[j];
      const double r2 = (d0 * d0 + d1 * d1) + d2 * d2;
      dx[q] = d0;
      dy[q] = d1;
      dz[q] = d2;
      dist2[q] = r2;
      touching[q] = r2 < rsum * rsum ? 1.0 : 0.0;
    }
    std::size_t k = 0, sorted = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    // Eight candidates at a time: each field's touching lanes compressed to
    // the front of a register and stored at the list's end (a store past it
    // stays inside the block's arrays: k <= q, so k + 8 <= q + 8 <= pairs).
    for (; sorted + 8 <= pairs; sorted += 8) {
      const std::size_t q = sorted;
      const __mmask8 touches = _mm512_cmp_pd_mask(_mm512_loadu_pd(touching + q), _mm512_setzero_pd(), _CMP_NEQ_OQ);
      const __mmask8 apart_lanes = static_cast<__mmask8>(~touches);
      const auto compress_pd = [&](double* to, const double* from) {
        _mm512_storeu_pd(to + k, _mm512_maskz_compress_pd(touches, _mm512_loadu_pd(from + q)));
      };
      const auto compress_u32 = [&](std::uint32_t* to, std::size_t at, __mmask8 lanes, const std::uint32_t* from) {
        const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(from + q));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(to + at), _mm256_maskz_compress_epi32(lanes, v));
      };
      compress_pd(t.dx, dx);
      compress_pd(t.dy, dy);
      compress_pd(t.dz, dz);
      compress_pd(t.dist2, dist2);
      compress_u32(t.c, k, touches, candidate + x_begin);
      compress_u32(t.i, k, touches, first_all);
      compress_u32(t.j, k, touches, second_all);
      compress_u32(apart, k_apart, apart_lanes, candidate + x_begin);
      const std::size_t n_touching = static_cast<std::size_t>(__builtin_popcount(touches));
      k += n_touching;
      k_apart += 8 - n_touching;
    }
#endif
    for (std::size_t q = sorted; q < pairs; ++q) {
      const std::uint32_t c = candidate[x_begin + q];
      t.c[k] = c;
      t.i[k] = first_all[q];
      t.j[k] = second_all[q];
      t.dx[k] = dx[q];
      t.dy[k] = dy[q];
      t.dz[k] = dz[q];
      t.dist2[k] = dist2[q];
      apart[k_apart] = c;
      const bool touches = touching[q] != 0.0;
      k += touches;
      k_apart += !touches;
    }
    return k;
  }

  // (A large sample: the touching pairs' contact records, two lines each,
  // while the next stage computes.)
  QS_STAGE void prefetch_records(const TouchingBlock& t, std::size_t k) const {
    for (std::size_t q = 0; q < k; ++q) {
      const char* record = reinterpret_cast<const char*>(&nl_.state[t.c[q]]);
      __builtin_prefetch(record);
      __builtin_prefetch(record + sizeof(ContactState) - 1);
    }
  }

  // Pairs apart: no force, and a contact that just opened forgets its
  // history (the results of pairs that were apart already are zero).
  QS_STAGE void forget_apart(const std::uint32_t* apart, std::size_t k_apart) {
    for (std::size_t q = 0; q < k_apart; ++q) {
      const std::uint32_t c = apart[q];
      if (!nl_.touching[c]) continue;
      nl_.touching[c] = 0;
      nl_.state[c].reset();
      r_.force[c].setZero();
      r_.moment[c].setZero();
      r_.overlap[c] = 0.0;
    }
  }

  // The touching pairs' particle data, side by side for the next stage.
  QS_STAGE void gather_particles(TouchingBlock& t, std::size_t k) const {
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t i = t.i[q], j = t.j[q];
      t.ri[q] = p_.radius[i];
      t.rj[q] = p_.radius[j];
      t.mi[q] = p_.mass[i];
      t.mj[q] = p_.mass[j];
      const Vec3 du = p_.u[j] - p_.u[i];
      t.dux[q] = du[0];
      t.duy[q] = du[1];
      t.duz[q] = du[2];
      t.wix[q] = p_.omega[i][0];
      t.wiy[q] = p_.omega[i][1];
      t.wiz[q] = p_.omega[i][2];
      t.wjx[q] = p_.omega[j][0];
      t.wjy[q] = p_.omega[j][1];
      t.wjz[q] = p_.omega[j][2];
    }
  }

  // Normal, relative velocity at the contact point, the normal law, the
  // tangential law's stiffness, normal damping.
  QS_STAGE void normal_stage(TouchingBlock& t, std::size_t k) const {
    const auto normal = normal_;
    const auto damping = damping_;
    const auto tangential = tangential_;
    const MatrixEntries l = l_;
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double ri = t.ri[q], rj = t.rj[q];
      const double rsum = ri + rj;
      const double dist = std::sqrt(t.dist2[q]);
      const double dx = t.dx[q], dy = t.dy[q], dz = t.dz[q];
      const double nx = dx / dist, ny = dy / dist, nz = dz / dist;
      const double overlap = rsum - dist;
      const double r_eff = ri * rj / rsum;
      const double m_eff = t.mi[q] * t.mj[q] / (t.mi[q] + t.mj[q]);
      const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
      // Velocity of j's contact point relative to i's, including the image's
      // field velocity L (h k) through L d:
      // v = (u_j - u_i) + L d - omega_j x (arm_j n) - omega_i x (arm_i n).
      double ldx, ldy, ldz;
      l.apply(dx, dy, dz, ldx, ldy, ldz);
      const double bjx = arm_j * nx, bjy = arm_j * ny, bjz = arm_j * nz;
      const double bix = arm_i * nx, biy = arm_i * ny, biz = arm_i * nz;
      const double wjx = t.wjx[q], wjy = t.wjy[q], wjz = t.wjz[q];
      const double wix = t.wix[q], wiy = t.wiy[q], wiz = t.wiz[q];
      const double vx = t.dux[q] + ldx - (wjy * bjz - wjz * bjy) - (wiy * biz - wiz * biy);
      const double vy = t.duy[q] + ldy - (wjz * bjx - wjx * bjz) - (wiz * bix - wix * biz);
      const double vz = t.duz[q] + ldz - (wjx * bjy - wjy * bjx) - (wix * biy - wiy * bix);
      const double vn = vx * nx + vy * ny + vz * nz;
      t.nx[q] = nx;
      t.ny[q] = ny;
      t.nz[q] = nz;
      t.vtx[q] = vx - vn * nx;
      t.vty[q] = vy - vn * ny;
      t.vtz[q] = vz - vn * nz;
      t.overlap[q] = overlap;
      t.m_eff[q] = m_eff;
      const double a = Normal::contact_radius(normal, r_eff, overlap);
      const double n_elastic = Normal::force(normal, a, overlap);
      t.n_elastic[q] = n_elastic;
      t.kt[q] = Tangential::stiffness(tangential, a);
      const double kn = Normal::stiffness(normal, a, overlap);
      // Damping never makes the normal force attractive.
      const double n_total = n_elastic - Damping::coefficient(damping, m_eff, kn) * vn;
      t.n_total[q] = n_total > 0.0 ? n_total : 0.0;
    }
  }

  // The touching pairs' histories, side by side; a contact that has just
  // closed starts from a fresh record.
  QS_STAGE void load_histories(TouchingBlock& t, std::size_t k) const {
    static const ContactState kFresh{};
    std::size_t loaded = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    if constexpr (kBranch)
      for (; loaded + 8 <= k; loaded += 8) {
        const ContactState* record[8];
        for (std::size_t e = 0; e < 8; ++e) {
          const std::uint32_t c = t.c[loaded + e];
          t.touched[loaded + e] = nl_.touching[c];
          record[e] = nl_.touching[c] ? &nl_.state[c] : &kFresh;
        }
        t.h.load_eight(loaded, record);
      }
#endif
    for (std::size_t q = loaded; q < k; ++q) {
      const std::uint32_t c = t.c[q];
      t.touched[q] = nl_.touching[c];
      t.h.load<kBranch>(q, nl_.touching[c] ? nl_.state[c] : kFresh);
    }
  }

  // Rotate the stored spring (and the branch axis, for a law with one) into
  // the current contact plane, and turn it with the pair's mean spin about
  // the normal (the twist part of a rigid rotation, as in YADE's ScGeom:
  // without it a pair spinning rigidly about n would see its tangential force
  // fixed in space; the first-order rotation is then rescaled to the old
  // magnitude). Then the tangential law's inputs.
  QS_STAGE void rotate_histories(TouchingBlock& t, std::size_t k) const {
    HistoryBlock& hb = t.h;
    const double history_dt = history_dt_;
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double nx = t.nx[q], ny = t.ny[q], nz = t.nz[q];
      const double sx = t.wix[q] + t.wjx[q], sy = t.wiy[q] + t.wjy[q], sz = t.wiz[q] + t.wjz[q];
      const double twist = 0.5 * ((sx * nx + sy * ny) + sz * nz) * history_dt;
      const bool rotate = t.touched[q] != 0.0;
      const double tx = hb.tx[q], ty = hb.ty[q], tz = hb.tz[q];
      const double t_old = std::sqrt((tx * tx + ty * ty) + tz * tz);
      double rx, ry, rz, t_new;
      project_and_twist(nx, ny, nz, twist, tx, ty, tz, rx, ry, rz, t_new);
      const double t_scale = t_old / t_new;
      hb.tx[q] = rotate ? (t_new > 0.0 ? rx * t_scale : rx) : tx;
      hb.ty[q] = rotate ? (t_new > 0.0 ? ry * t_scale : ry) : ty;
      hb.tz[q] = rotate ? (t_new > 0.0 ? rz * t_scale : rz) : tz;
      if constexpr (kBranch) {
        const double ex = hb.ex[q], ey = hb.ey[q], ez = hb.ez[q];
        double ax, ay, az, e_norm;
        project_and_twist(nx, ny, nz, twist, ex, ey, ez, ax, ay, az, e_norm);
        hb.ex[q] = rotate ? (e_norm > 0.0 ? ax / e_norm : ax) : ex;
        hb.ey[q] = rotate ? (e_norm > 0.0 ? ay / e_norm : ay) : ey;
        hb.ez[q] = rotate ? (e_norm > 0.0 ? az / e_norm : az) : ez;
      }
      hb.dx[q] = t.vtx[q] * history_dt;
      hb.dy[q] = t.vty[q] * history_dt;
      hb.dz[q] = t.vtz[q] * history_dt;
      hb.normal_force[q] = t.n_elastic[q];
      hb.stiffness[q] = t.kt[q];
    }
  }

  // Tangential damping while sticking; the pair's force on i and n x f.
  QS_STAGE void tangential_damping(TouchingBlock& t, std::size_t k) const {
    const HistoryBlock& hb = t.h;
    const auto damping = damping_;
#pragma omp simd
    for (std::size_t q = 0; q < k; ++q) {
      const double nx = t.nx[q], ny = t.ny[q], nz = t.nz[q];
      const double c_t = Damping::coefficient(damping, t.m_eff[q], t.kt[q]);
      const bool stick = hb.sliding[q] == 0.0;
      const double fx = stick ? hb.tx[q] + c_t * t.vtx[q] : hb.tx[q];
      const double fy = stick ? hb.ty[q] + c_t * t.vty[q] : hb.ty[q];
      const double fz = stick ? hb.tz[q] + c_t * t.vtz[q] : hb.tz[q];
      const double n_total = t.n_total[q];
      t.fx[q] = fx - n_total * nx;  // on i
      t.fy[q] = fy - n_total * ny;
      t.fz[q] = fz - n_total * nz;
      t.mx[q] = ny * fz - nz * fy;  // n x f
      t.my[q] = nz * fx - nx * fz;
      t.mz[q] = nx * fy - ny * fx;
    }
  }

  // The histories back into their records; the pair results: all of them
  // when asked for (or when the team is not the one planned, which sums
  // every particle from them), else only those the shared particles' sums
  // will read.
  QS_STAGE void store(TouchingBlock& t, std::size_t k, bool planned) {
    HistoryBlock& hb = t.h;
    std::size_t stored = 0;
#if defined(QUICKSAND_SIMD_INTRINSICS)
    if constexpr (kBranch)
      for (; stored + 8 <= k; stored += 8) {
        ContactState* record[8];
        for (std::size_t e = 0; e < 8; ++e) record[e] = &nl_.state[t.c[stored + e]];
        hb.store_eight(stored, record);
      }
#endif
    const bool store_all = pair_results_ || !planned;
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t c = t.c[q];
      if (q >= stored) hb.store<kBranch>(q, nl_.state[c]);
      nl_.touching[c] = 1;
      if (store_all || slot_of(t.i[q]) != ThreadPlan::kNotShared || slot_of(t.j[q]) != ThreadPlan::kNotShared) {
        r_.force[c] = Vec3(t.fx[q], t.fy[q], t.fz[q]);
        r_.overlap[c] = t.overlap[q];
        r_.moment[c] = Vec3(t.mx[q], t.my[q], t.mz[q]);
      }
    }
  }

  // The forces and torques onto the particles: this thread's own, and the
  // partial sums of the shared ones it starts (a shared particle another
  // thread started is finished from the pair results). The blocks run in
  // pair order, so each particle receives its pairs in ascending order, as
  // a gather over its pairs would (a pair apart adds nothing: its results
  // are zero); f - x is the reaction.
  QS_STAGE void sum_onto_particles(const TouchingBlock& t, std::size_t k, std::size_t tid) {
    const auto sum_of = [&](std::uint32_t x, Vec3*& f, Vec3*& tq) {
      const std::uint32_t slot = slot_of(x);
      if (slot == ThreadPlan::kNotShared) {
        f = &p_.force[x];
        tq = &p_.torque[x];
      } else if (plan_.shared_first_thread[slot] == tid) {
        f = &partial_force_[slot];
        tq = &partial_torque_[slot];
      } else {
        f = tq = nullptr;
      }
    };
    // A particle's pairs as `first` are consecutive: its sum stays in
    // registers over the run (a store and reload per pair would chain).
    Vec3 *run_f = nullptr, *run_tq = nullptr;
    std::uint32_t run = 0;
    double f0 = 0, f1 = 0, f2 = 0, m0 = 0, m1 = 0, m2 = 0;
    const auto end_run = [&] {
      if (run_f == nullptr) return;
      *run_f = Vec3(f0, f1, f2);
      *run_tq = Vec3(m0, m1, m2);
      run_f = nullptr;
    };
    for (std::size_t q = 0; q < k; ++q) {
      const std::uint32_t i = t.i[q], j = t.j[q];
      Vec3 *fj, *mj;
      sum_of(j, fj, mj);
      if (fj != nullptr) {
        const double arm_j = t.rj[q] - 0.5 * t.overlap[q];
        (*fj)[0] -= t.fx[q];
        (*fj)[1] -= t.fy[q];
        (*fj)[2] -= t.fz[q];
        (*mj)[0] += arm_j * t.mx[q];
        (*mj)[1] += arm_j * t.my[q];
        (*mj)[2] += arm_j * t.mz[q];
      }
      if (run_f == nullptr || i != run) {
        end_run();
        sum_of(i, run_f, run_tq);
        if (run_f == nullptr) continue;
        run = i;
        f0 = (*run_f)[0], f1 = (*run_f)[1], f2 = (*run_f)[2];
        m0 = (*run_tq)[0], m1 = (*run_tq)[1], m2 = (*run_tq)[2];
      }
      const double arm_i = t.ri[q] - 0.5 * t.overlap[q];
      f0 += t.fx[q];
      f1 += t.fy[q];
      f2 += t.fz[q];
      m0 += arm_i * t.mx[q];
      m1 += arm_i * t.my[q];
      m2 += arm_i * t.mz[q];
    }
    end_run();
  }

  Particles& p_;
  NeighborList& nl_;
  PairResults& r_;
  const ThreadPlan& plan_;
  std::vector<Vec3>&partial_force_, &partial_torque_;
  const typename Normal::Params normal_;
  const typename Damping::Params damping_;
  const typename Tangential::Params tangential_;
  const double mu_, history_dt_;
  const bool pair_results_;
  // h and L as scalars for the SIMD stages (h d and L d in Eigen's order).
  const MatrixEntries h_, l_;
  const bool prefetch_, any_shared_;
};

QUICKSAND_SIMD_END

}  // namespace

template <class Normal, class Damping, class Tangential>
bool Stepper::pair_forces_with(System& s, double history_dt, bool kick_after, bool pair_results) {
  Particles& p = s.particles;
  const ThreadPlan& plan = plan_;
  const std::uint32_t* candidate = s.neighbors.candidates.data();
  const std::size_t candidates = s.neighbors.candidates.size();
  BlockPipeline<Normal, Damping, Tangential> pipeline(s, s.results_, plan, partial_force_, partial_torque_,
                                                      history_dt, pair_results);
  bool planned_team = true;
  on_each_thread([&](std::size_t threads, std::size_t tid) {
    const bool planned = threads == plan.threads();
    if (tid == 0) planned_team = planned;
    const double started = omp_get_wtime();
    if (planned) {
      const ThreadRange mine = plan.particles(tid);
      for (std::size_t x = mine.begin; x < mine.end; ++x) {
        p.force[x].setZero();
        p.torque[x].setZero();
      }
      for (std::size_t slot = 0; slot < partial_force_.size(); ++slot)
        if (plan.shared_first_thread[slot] == tid) {
          partial_force_[slot].setZero();
          partial_torque_[slot].setZero();
        }
    }
    // This thread's candidates: those among its pairs.
    const auto first_candidate_from = [&](std::size_t c) {
      return static_cast<std::size_t>(std::lower_bound(candidate, candidate + candidates, c) - candidate);
    };
    const ThreadRange mine =
        planned ? ThreadRange{first_candidate_from(plan.pairs(tid).begin), first_candidate_from(plan.pairs(tid).end)}
                : even_range(candidates, threads, tid);
    for (std::size_t x = mine.begin; x < mine.end; x += kPairBlock)
      pipeline.run(x, std::min(mine.end, x + kPairBlock), planned, tid);
    if (planned) {
      // The balance times the pairs alone: the barrier ends them, and the
      // team waits there for the slower thread whatever the rest of the
      // step takes (timing each thread's whole share instead gave the
      // thread whose kick and drift stall on the lines the other one reads
      // fewer pairs, and the other then waited for it).
      const double computed = omp_get_wtime() - started;
      team_barrier(threads);
      const double waited = omp_get_wtime();
      for (std::size_t slot = plan.shared_start[tid]; slot < plan.shared_start[tid + 1]; ++slot)
        finish_shared(s, slot);
      // This thread's particles have all their forces now (its shared ones
      // it has just finished, the others only its pairs touch): the step's
      // closing kick needs no other thread, and no region of its own.
      if (kick_after) half_kick(p, plan.particles(tid), 0.5 * s.dt);
      if (threads > 1) balance.record(tid, plan.pairs(tid).end - plan.pairs(tid).begin, computed);
      if (StepPhases::Thread* timed = phases.of(tid)) {
        timed->pairs += computed;
        timed->barrier += waited - started - computed;
        timed->finish += omp_get_wtime() - waited;
      }
    } else if (StepPhases::Thread* timed = phases.of(tid)) {
      timed->pairs += omp_get_wtime() - started;  // (the sums follow on one thread)
    }
  });
  return planned_team;
}

bool Stepper::pair_forces(System& s, double history_dt, bool kick_after, bool pair_results) {
  bool planned = true;
  s.contact.visit([&](auto normal, auto damping, auto tangential) {
    planned = pair_forces_with<typename decltype(normal)::type, typename decltype(damping)::type,
                               typename decltype(tangential)::type>(s, history_dt, kick_after, pair_results);
  });
  return planned;
}

#undef QS_STAGE

}  // namespace qs
