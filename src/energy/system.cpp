#include "loosepack/energy/system.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/parallel.hpp"

namespace loosepack {

namespace {
constexpr int prefetch_distance = 16;  // particles ahead, in the gather and the scatter
}  // namespace

template <int D, class T>
System<D, T>::System(const Packing<D>& packing, double skin, double inner_skin)
    : box_(packing.box), normal_{packing.kn}, mu_(packing.mu), particles_(packing.size()) {
  radii_.reserve(packing.diameters.size());
  for (double d : packing.diameters) radii_.push_back(0.5 * d);
  const double d_max = 2.0 * *std::max_element(radii_.begin(), radii_.end());
  // Minimum image sees one copy of each neighbour only while the box is wider than
  // 2 (d_max + skin) across every pair of faces.
  if (!(std::abs(box_.shear) <= 0.5))
    throw InputError(fmt::format("box shear {} is outside [-0.5, 0.5]", box_.shear));
  const double width = box_.width();
  if (width <= 2.0 * d_max)
    throw InputError(fmt::format(
        "box {} {:.6g} is not larger than twice the largest diameter {:.6g}: a particle "
        "would touch two images of another; use more particles",
        box_.sheared() ? "width" : "side", width, d_max));
  skin_ = std::min(skin, 0.5 * width - d_max - 1e-12 * width);
  inner_skin_ = std::min(inner_skin, skin_);

  const auto n = static_cast<std::size_t>(particles_);
  internal_.resize(n);
  internal_force_.resize(static_cast<std::size_t>(force_stride) * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k)
      internal_[i].x[k] = packing.positions.size() == n ? packing.positions[i][k] : 0.0;
    internal_[i].radius = radii_[i];
  }
  // The order depends on the packing only (not on the skin), so every evaluation at the same
  // x sums the same terms in the same order, whatever the history of list builds.
  order_ = spatial_order(box_, internal_.data(), particles_, d_max);
  internal_radii_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    internal_radii_[p] = radii_[static_cast<std::size_t>(order_[p])];
    internal_[p].radius = internal_radii_[p];
  }
  if constexpr (T::has_springs) {
    if (packing.positions.size() != n)
      throw InputError("a frictional system needs the positions of its strain step");
    SpringState<D>& s = springs_;
    s.mu = packing.mu;
    s.kt = packing.kt;
    s.reference.resize(n);
    for (std::size_t p = 0; p < n; ++p) s.reference[p] = packing.positions[static_cast<std::size_t>(order_[p])];
    s.rotation.assign(n * rotation_dofs<D>, 0.0);
    s.torque.assign(n * rotation_dofs<D>, 0.0);
    std::vector<int> internal_of(n);
    for (std::size_t p = 0; p < n; ++p) internal_of[static_cast<std::size_t>(order_[p])] = static_cast<int>(p);
    for (const auto& record : packing.springs) {
      if (record.i < 0 || record.j < 0 || record.i >= particles_ || record.j >= particles_ ||
          record.i == record.j)
        throw InputError(fmt::format("spring of contact ({}, {}) names no pair of particles",
                                     record.i, record.j));
      const int a = internal_of[static_cast<std::size_t>(record.i)];
      const int b = internal_of[static_cast<std::size_t>(record.j)];
      // Stored against the lower internal index: the spring of b against a is -xi.
      if (a < b)
        s.committed.push_back({a, b, record.spring});
      else
        s.committed.push_back({b, a, Vec<D>(-record.spring)});
    }
    const auto before = [](const auto& u, const auto& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; };
    const auto same = [](const auto& u, const auto& v) { return u.a == v.a && u.b == v.b; };
    std::sort(s.committed.begin(), s.committed.end(), before);
    if (std::adjacent_find(s.committed.begin(), s.committed.end(), same) != s.committed.end())
      throw InputError("a contact's spring is listed twice");
    // Every contact at the step's start carries a spring, zero unless committed earlier;
    // a committed spring whose contact the strain step opened is deleted (DESIGN.md 2).
    std::vector<ListParticle<D>> start(n);
    for (std::size_t p = 0; p < n; ++p) {
      for (int k = 0; k < D; ++k) start[p].x[k] = s.reference[p][k];
      start[p].radius = internal_radii_[p];
    }
    VerletList<D> touching;
    touching.build(box_, start.data(), particles_, 0.0);
    std::vector<typename SpringState<D>::Committed> at_start;
    for (const auto& pair : touching.pairs()) {
      const Vec<D> r = s.reference[static_cast<std::size_t>(pair.i)] + pair.shift -
                       s.reference[static_cast<std::size_t>(pair.j)];
      const double reach = internal_radii_[static_cast<std::size_t>(pair.i)] +
                           internal_radii_[static_cast<std::size_t>(pair.j)];
      if (r.squaredNorm() < reach * reach)
        at_start.push_back({std::min(pair.i, pair.j), std::max(pair.i, pair.j), Vec<D>::Zero()});
    }
    std::sort(at_start.begin(), at_start.end(), before);
    at_start.erase(std::unique(at_start.begin(), at_start.end(), same), at_start.end());
    std::vector<typename SpringState<D>::Committed> kept;
    kept.reserve(at_start.size());
    auto committed = s.committed.begin();
    for (const auto& c : at_start) {
      while (committed != s.committed.end() && before(*committed, c)) ++committed;
      kept.push_back(committed != s.committed.end() && same(*committed, c) ? *committed : c);
    }
    s.committed = std::move(kept);
  }
}

template <int D, class T>
void System<D, T>::map_springs() {
  if constexpr (T::has_springs) {
    SpringState<D>& s = springs_;
    const auto& pairs = list_.ordered_pairs();
    s.slot.assign(pairs.size(), -1);
    if (s.committed.empty()) return;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = std::min(pairs[k].i, pairs[k].j), b = std::max(pairs[k].i, pairs[k].j);
      const auto it = std::lower_bound(
          s.committed.begin(), s.committed.end(), std::pair{a, b},
          [](const auto& c, const std::pair<int, int>& key) {
            return c.a != key.first ? c.a < key.first : c.b < key.second;
          });
      if (it != s.committed.end() && it->a == a && it->b == b)
        s.slot[k] = static_cast<int>(it - s.committed.begin());
    }
  }
}

template <int D, class T>
void System<D, T>::gather_internal_x() {
  internal_x_.resize(size());
  for (int p = 0; p < particles_; ++p)
    for (int k = 0; k < D; ++k)
      internal_x_[D * p + k] = internal_[static_cast<std::size_t>(p)].x[k];
}

template <int D, class T>
void System<D, T>::set_energy_anchor(const Eigen::VectorXd& x_ref)
  requires(!T::has_springs)
{
  refresh(x_ref);
  gather_internal_x();
  anchor_.reset(list_.pairs(), internal_radii_, normal_.kn, internal_x_);
  anchored_ = true;
}

template <int D, class T>
void System<D, T>::refresh(const Eigen::VectorXd& x) {
  const double* in = x.data();
  ListParticle<D>* out = internal_.data();
  const int* order = order_.data();
  const bool direct = internal_order_;
  bool build = list_needs_build_ || list_.reference().size() != internal_.size();
  bool select = build;
  if (build) {
    for (int p = 0; p < particles_; ++p)
      for (int k = 0; k < D; ++k) out[p].x[k] = in[D * source_of(p) + k];
  } else {
    // The gather and the displacement check in one pass. The check compares with the last
    // evaluation, whose positions are in the lines being written, rather than with the
    // positions at the selection, which would be one more array to stream: the sum of the
    // largest moves of each evaluation bounds every particle's move since the selection.
    const int n = particles_;
    const double worst = parallel::max_over(n, [&](Eigen::Index begin, Eigen::Index end) {
      double largest = 0.0;
      for (int p = static_cast<int>(begin); p < end; ++p) {
        // The input order is any order: fetch ahead, for systems larger than the caches.
        if (!direct && p + prefetch_distance < n)
          __builtin_prefetch(in + D * order[p + prefetch_distance]);
        const double* xi = in + D * (direct ? p : order[p]);
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) {
          const double d = xi[k] - out[p].x[k];
          d2 += d * d;
          out[p].x[k] = xi[k];
        }
        largest = std::max(largest, d2);
      }
      return largest;
    }, D);
    travel_ += std::sqrt(worst);
    select = travel_ > 0.5 * inner_skin_;
  }
  if (select && !build) {
    // New candidates come from the list while it holds every pair within the inner skin.
    const ListParticle<D>* ref = list_.reference().data();
    const double worst = parallel::max_over(particles_, [&](Eigen::Index begin, Eigen::Index end) {
      double largest = 0.0;
      for (Eigen::Index p = begin; p < end; ++p) {
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) d2 += (out[p].x[k] - ref[p].x[k]) * (out[p].x[k] - ref[p].x[k]);
        largest = std::max(largest, d2);
      }
      return largest;
    }, D);
    const double slack = 0.5 * (skin_ - inner_skin_);
    build = worst > slack * slack;
  }
  if (build) {
    list_.build(box_, out, particles_, skin_);
    list_needs_build_ = false;
    map_springs();
  }
  if (select) {
    list_.select(out, inner_skin_);
    travel_ = 0.0;
  }
}

namespace {

// A pair as the force loop sees it. Particle i is taken through the pair's periodic image as
// (x_i + shift, -R_i), so that one subtraction of particle j's (x_j, R_j) gives
// (r, -(R_i + R_j)), and squaring gives both |r|^2 and the squared reach. The SSE2 and the
// plain forms do the same operations in the same order, r = (x_i + shift) - x_j and
// |r|^2 = (r_x^2 + r_y^2) + r_z^2, so they agree bit for bit, and every evaluation at the
// same x gives the same bits whatever list build it uses.
template <int D>
struct PairGeometry {
#ifdef __SSE2__
  __m128d d0, d1;  // (r_x, r_y); 3D (r_z, -reach), 2D (-reach, 0)
#else
  double r[D], minus_reach;
#endif
  double r2, reach2;

  PairGeometry(const ListParticle<D>& a, const ListParticle<D>& shift, const ListParticle<D>& b) {
#ifdef __SSE2__
    // The sign bit of the radius lane (the high lane in 3D, the low one in 2D).
    const __m128d radius_sign = D == 3 ? _mm_set_pd(-0.0, 0.0) : _mm_set_pd(0.0, -0.0);
    const __m128d a0 = _mm_add_pd(_mm_load_pd(a.x), _mm_load_pd(shift.x));
    const __m128d a1 =
        _mm_add_pd(_mm_xor_pd(_mm_load_pd(a.x + 2), radius_sign), _mm_load_pd(shift.x + 2));
    d0 = _mm_sub_pd(a0, _mm_load_pd(b.x));
    d1 = _mm_sub_pd(a1, _mm_load_pd(b.x + 2));
    const __m128d q0 = _mm_mul_pd(d0, d0);
    const __m128d q1 = _mm_mul_pd(d1, d1);
    const __m128d xy = _mm_add_sd(q0, _mm_unpackhi_pd(q0, q0));
    if constexpr (D == 3) {
      r2 = _mm_cvtsd_f64(_mm_add_sd(xy, q1));
      reach2 = _mm_cvtsd_f64(_mm_unpackhi_pd(q1, q1));
    } else {
      r2 = _mm_cvtsd_f64(xy);
      reach2 = _mm_cvtsd_f64(q1);
    }
#else
    for (int k = 0; k < D; ++k) r[k] = (a.x[k] + shift.x[k]) - b.x[k];
    minus_reach = (-a.radius + shift.radius) - b.radius;
    r2 = r[0] * r[0] + r[1] * r[1];
    if constexpr (D == 3) r2 += r[2] * r[2];
    reach2 = minus_reach * minus_reach;
#endif
  }

  bool touching() const { return r2 < reach2; }

  double distance() const {
#ifdef __SSE2__
    const __m128d v = _mm_set_sd(r2);
    return _mm_cvtsd_f64(_mm_sqrt_sd(v, v));  // std::sqrt would also test for errno
#else
    return std::sqrt(r2);
#endif
  }

  double reach() const {
#ifdef __SSE2__
    return -_mm_cvtsd_f64(D == 3 ? _mm_unpackhi_pd(d1, d1) : d1);
#else
    return -minus_reach;
#endif
  }

  // n = r / |r| from inv = 1 / |r|.
  void normal(double inv, double* n) const {
#ifdef __SSE2__
    _mm_storeu_pd(n, _mm_mul_pd(d0, _mm_set1_pd(inv)));
    if constexpr (D == 3) _mm_store_sd(n + 2, _mm_mul_sd(d1, _mm_set_sd(inv)));
#else
    for (int k = 0; k < D; ++k) n[k] = r[k] * inv;
#endif
  }
};

// f_i += fn n, f_j -= fn n.
template <int D>
inline void add_pair_force(double* fi, double* fj, const Vec<D>& n, double fn) {
#ifdef __SSE2__
  const __m128d s = _mm_set1_pd(fn);
  const __m128d f0 = _mm_mul_pd(_mm_loadu_pd(n.data()), s);
  _mm_storeu_pd(fi, _mm_add_pd(_mm_loadu_pd(fi), f0));
  _mm_storeu_pd(fj, _mm_sub_pd(_mm_loadu_pd(fj), f0));
  if constexpr (D == 3) {
    const __m128d f1 = _mm_mul_sd(_mm_load_sd(n.data() + 2), s);
    _mm_store_sd(fi + 2, _mm_add_sd(_mm_load_sd(fi + 2), f1));
    _mm_store_sd(fj + 2, _mm_sub_sd(_mm_load_sd(fj + 2), f1));
  }
#else
  for (int k = 0; k < D; ++k) {
    const double fk = fn * n[k];
    fi[k] += fk;
    fj[k] -= fk;
  }
#endif
}

}  // namespace

// The one pair loop over candidates [begin, end): calls visit(m, pair, n, distance, overlap)
// for every overlapping pair, in list order; m is the candidate's position in
// neighbour_list().candidates(), pair holds internal indices. It screens the candidates
// only, most of which touch (the inner skin is small), so the branch on touching is mostly
// taken and cheap even for lists too long for the predictor to learn; over the whole list
// it would be close to a coin flip.
template <int D, class T>
template <class Visit, class VisitOpen>
void System<D, T>::for_candidates(int begin, int end, Visit&& visit, VisitOpen&& visit_open) {
  const ListParticle<D>* particle = internal_.data();
  const ListParticle<D>* shifts = list_.shift_records().data();
  const CompactPair* candidate = list_.candidates().data();
  for (int m = begin; m < end; ++m) {
    const CompactPair& pair = candidate[m];
    const PairGeometry<D> g(particle[pair.i], shifts[pair.image], particle[pair.j]);
    const bool touching = g.touching();
    if constexpr (std::is_same_v<std::decay_t<VisitOpen>, std::nullptr_t>) {
      if (!touching) continue;
    } else if (!touching) {
      const double dist = g.distance();
      Vec<D> n = Vec<D>::UnitX();
      if (dist > 0.0) g.normal(1.0 / dist, n.data());
      visit_open(m, pair, n, dist, g.reach() - dist);
      continue;
    }
    const double dist = g.distance();
    Vec<D> n = Vec<D>::UnitX();
    // Coincident centres have no normal; any fixed direction keeps the force finite.
    if (dist > 0.0) g.normal(1.0 / dist, n.data());
    visit(m, pair, n, dist, g.reach() - dist);
  }
}

// The same over every candidate at x, with index the pair's position in
// neighbour_list().ordered_pairs().
template <int D, class T>
template <class Visit, class VisitOpen>
void System<D, T>::for_each_pair(const Eigen::VectorXd& x, Visit&& visit, VisitOpen&& visit_open) {
  refresh(x);
  const int* pair_of = list_.candidate_pairs().data();
  const int candidate_count = static_cast<int>(list_.candidates().size());
  const auto visit_listed = [&](int m, const CompactPair& pair, const Vec<D>& n, double dist,
                                double overlap) { visit(pair_of[m], pair, n, dist, overlap); };
  if constexpr (std::is_same_v<std::decay_t<VisitOpen>, std::nullptr_t>) {
    for_candidates(0, candidate_count, visit_listed, nullptr);
  } else {
    for_candidates(0, candidate_count, visit_listed,
                   [&](int m, const CompactPair& pair, const Vec<D>& n, double dist,
                       double overlap) { visit_open(pair_of[m], pair, n, dist, overlap); });
  }
}

template <int D, class T>
template <class Visit>
void System<D, T>::for_each_contact(const Eigen::VectorXd& x, Visit&& visit) {
  for_each_pair(x, std::forward<Visit>(visit), nullptr);
}

template <int D, class T>
void System<D, T>::cut_blocks() {
  const std::vector<CompactPair>& candidates = list_.candidates();
  const int count = static_cast<int>(candidates.size());
  const parallel::Blocks blocks = parallel::blocks_of(count);
  block_rows_.assign(static_cast<std::size_t>(blocks.count) + 1, particles_);
  block_candidates_.assign(static_cast<std::size_t>(blocks.count) + 1, count);
  block_rows_[0] = 0;
  block_candidates_[0] = 0;
  // Block b starts at the first row (candidates come sorted by i) at or after candidate
  // b * size, so that each block owns its rows whole.
  Eigen::Index b = 1;
  for (int m = 0; m < count && b < blocks.count; ++m) {
    if (m < blocks.begin(b) || (m > 0 && candidates[static_cast<std::size_t>(m)].i ==
                                              candidates[static_cast<std::size_t>(m - 1)].i))
      continue;
    block_rows_[static_cast<std::size_t>(b)] = candidates[static_cast<std::size_t>(m)].i;
    block_candidates_[static_cast<std::size_t>(b)] = m;
    ++b;
  }
  block_totals_.resize(static_cast<std::size_t>(blocks.count));
  spills_.resize(static_cast<std::size_t>(blocks.count));
  blocks_selection_ = list_.selections();
}

template <int D, class T>
double System<D, T>::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& force) {
  if constexpr (T::has_springs) return evaluate_frictional(x, force);
  if (force.size() != size()) force.resize(size());
  refresh(x);
  if (blocks_selection_ != list_.selections()) cut_blocks();
  const int block_count = static_cast<int>(block_totals_.size());
  const int team = parallel::threads();
  const HarmonicNormal normal = normal_;  // a local copy: the force stores cannot alias it
  // In the internal order the loop adds straight into force, zeroed first; otherwise into
  // internal_force_, copied out after.
  const bool direct = internal_order_;
  double* out = force.data();
  double* f = direct ? out : internal_force_.data();
  const int* order = order_.data();
  const auto zero = [&](int begin, int end) {
    std::fill(out + static_cast<std::ptrdiff_t>(D) * begin, out + static_cast<std::ptrdiff_t>(D) * end, 0.0);
  };

  // Block b sums its energy, virial, normal forces and contacts in list order and adds its
  // contacts' forces to the particles of its own rows; a force on a particle of another
  // block's rows (the j side of a pair across the border) waits in spills_[b].
  const auto run_block = [&](int b) {
    const int own_begin = block_rows_[static_cast<std::size_t>(b)];
    const int own_end = block_rows_[static_cast<std::size_t>(b) + 1];
    std::vector<Spill>& spill = spills_[static_cast<std::size_t>(b)];
    spill.clear();
    BlockTotals t;
    for_candidates(block_candidates_[static_cast<std::size_t>(b)],
                   block_candidates_[static_cast<std::size_t>(b) + 1],
                   [&](int, const CompactPair& pair, const Vec<D>& n, double dist, double overlap) {
      const double fn = normal.force(overlap);
      double* fi = f + force_stride * static_cast<std::ptrdiff_t>(pair.i);
      if (pair.j >= own_begin && pair.j < own_end) {
        add_pair_force<D>(fi, f + force_stride * static_cast<std::ptrdiff_t>(pair.j), n, fn);
      } else {
        Spill& s = spill.emplace_back();
        s.particle = pair.j;
        add_pair_force<D>(fi, s.force, n, fn);  // s.force = -fn n
      }
      t.energy += normal.energy(overlap);
      t.virial += fn * dist;
      t.sum_fn += fn;
      ++t.contacts;
    }, nullptr);
    block_totals_[static_cast<std::size_t>(b)] = t;
  };
  // Then the spills of the particles in [begin, end), block after block, and those forces
  // back to the input order (the internal ones left zero for the next evaluation).
  const auto add_spills = [&](int begin, int end) {
    for (const std::vector<Spill>& spill : spills_)
      for (const Spill& s : spill)
        if (s.particle >= begin && s.particle < end)
          for (int k = 0; k < D; ++k) f[force_stride * s.particle + k] += s.force[k];
  };
  const auto copy_out = [&](int begin, int end) {
    for (int p = begin; p < end; ++p) {
      if (p + prefetch_distance < end) __builtin_prefetch(out + D * order[p + prefetch_distance], 1);
      for (int k = 0; k < D; ++k) {
        out[D * order[p] + k] = f[force_stride * p + k];
        f[force_stride * p + k] = 0.0;
      }
    }
  };
  if (block_count == 1 || !parallel::threaded(static_cast<Eigen::Index>(D) * particles_)) {
    if (direct) zero(0, particles_);
    for (int b = 0; b < block_count; ++b) run_block(b);
    add_spills(0, particles_);
    if (!direct) copy_out(0, particles_);
  } else {
#pragma omp parallel num_threads(team)
    {
      // Each thread keeps the rows of its blocks throughout: it zeroes their forces, runs
      // the blocks, adds their spills and copies their forces out.
      const int parts = omp_get_num_threads(), t = omp_get_thread_num();
      const int first = block_count * t / parts, last = block_count * (t + 1) / parts;
      const int rows_begin = block_rows_[static_cast<std::size_t>(first)];
      const int rows_end = block_rows_[static_cast<std::size_t>(last)];
      if (direct) {
        zero(rows_begin, rows_end);
#pragma omp barrier
      }
      for (int b = first; b < last; ++b) run_block(b);
#pragma omp barrier
      add_spills(rows_begin, rows_end);
      if (!direct) copy_out(rows_begin, rows_end);
    }
  }
  BlockTotals all = block_totals_.front();
  for (std::size_t b = 1; b < block_totals_.size(); ++b) {
    all.energy += block_totals_[b].energy;
    all.virial += block_totals_[b].virial;
    all.sum_fn += block_totals_[b].sum_fn;
    all.contacts += block_totals_[b].contacts;
  }
  if (anchored_) {
    gather_internal_x();
    energy_change_ = anchor_.change(list_.pairs(), internal_radii_, internal_x_);
  } else {
    energy_change_ = 0.0;
  }
  totals_.energy = all.energy;
  totals_.pressure = all.virial / (D * box_.volume());
  totals_.contacts = all.contacts;
  totals_.mean_normal_force = all.contacts > 0 ? all.sum_fn / all.contacts : 0.0;
  return all.energy;
}

template <int D, class T>
Vec<D> System<D, T>::relative_displacement(int index, int a, int b) const
  requires(T::has_springs)
{
  // Clang 14 instantiates this for System<D> too (explicit instantiation ignores the
  // constraint), so the bodies are guarded once more.
  if constexpr (T::has_springs) {
    const SpringState<D>& s = springs_;
    Vec<D> u = (Eigen::Map<const Vec<D>>(internal_[a].x) - s.reference[a]) -
               (Eigen::Map<const Vec<D>>(internal_[b].x) - s.reference[b]);
    if (s.step_shear != 0.0) {
      const auto image = list_.ordered_pairs()[static_cast<std::size_t>(index)].image;
      u[0] += s.step_shear * list_.shifts()[static_cast<std::size_t>(image)][1];
    }
    return u;
  } else {
    return Vec<D>::Zero();
  }
}

template <int D, class T>
Rot<D> System<D, T>::rotation_sum(int a, int b) const
  requires(T::has_springs)
{
  if constexpr (T::has_springs) {
    constexpr int R = rotation_dofs<D>;
    using ConstRotMap = Eigen::Map<const Rot<D>>;
    const double* q = springs_.rotation.data();
    return ConstRotMap(q + R * a) + ConstRotMap(q + R * b);
  } else {
    return Rot<D>::Zero();
  }
}

// The tangential state of the contact at list position index (internal a < b, normal n)
// at the current coordinates. A pair that was not in contact when the step started has no
// spring yet: it forms within the step and is created at zero when the step is committed.
// (Giving it the relative displacement since the step started instead, which predates the
// contact, sets FIRE and steepest descent on limit cycles in 3D packings at mu = 1.)
template <int D, class T>
TangentialForce<D> System<D, T>::contact_tangential(int index, int a, int b, const Vec<D>& n,
                                                    double dist, double fn) const
  requires(T::has_springs)
{
  if constexpr (T::has_springs) {
    const SpringState<D>& s = springs_;
    const int slot = s.slot[static_cast<std::size_t>(index)];
    if (slot < 0) return {};
    return tangential_force<D>(s.committed[static_cast<std::size_t>(slot)].xi,
                               relative_displacement(index, a, b), rotation_sum(a, b), n,
                               dist > 0.0 ? 1.0 / dist : 0.0, s.kt, s.mu * fn);
  } else {
    return {};
  }
}

template <int D, class T>
void System<D, T>::add_to_batch(ContactBatch& batch, int index, int a, int b, const Vec<D>& n,
                                double dist, double overlap, double fn) const
  requires(T::has_springs)
{
  if constexpr (T::has_springs) {
    const SpringState<D>& s = springs_;
    const int slot = s.slot[static_cast<std::size_t>(index)];
    const int k = batch.count++;
    batch.a[k] = a;
    batch.b[k] = b;
    batch.n[k] = n;
    batch.dist[k] = dist;
    batch.inv_dist[k] = dist > 0.0 ? 1.0 / dist : 0.0;
    batch.overlap[k] = overlap;
    batch.fn[k] = fn;
    batch.sprung[k] = slot >= 0;
    batch.open[k] = false;
    if (slot >= 0) {
      batch.xi0[k] = s.committed[static_cast<std::size_t>(slot)].xi;
      batch.u[k] = relative_displacement(index, a, b);
      batch.w[k] = rotation_sum(a, b);
      batch.limit[k] = s.limits_frozen ? s.limit[static_cast<std::size_t>(slot)] : s.mu * fn;
    } else {
      batch.xi0[k].setZero();
      batch.u[k].setZero();
      batch.w[k].setZero();
      batch.limit[k] = 0.0;
    }
  } else {
    (void)batch, (void)index, (void)a, (void)b, (void)n, (void)dist, (void)overlap, (void)fn;
  }
}

// The same pair loop with the spring model of DESIGN.md section 2: each contact's trial
// spring from its committed spring and the contact-point displacement since the step
// started, projected onto the Coulomb cone; forces, and torques over R as the forces of the
// arc-length rotations.
template <int D, class T>
double System<D, T>::evaluate_frictional(const Eigen::VectorXd& x, Eigen::VectorXd& force) {
  if constexpr (T::has_springs) {
    constexpr int R = rotation_dofs<D>;
    using RotMap = Eigen::Map<Rot<D>>;
    if (force.size() != size()) force.resize(size());
    SpringState<D>& s = springs_;
    const double* in = x.data() + static_cast<std::ptrdiff_t>(D) * particles_;
    for (int p = 0; p < particles_; ++p)
      for (int k = 0; k < R; ++k) s.rotation[R * p + k] = in[R * source_of(p) + k];

    double potential = 0.0, elastic = 0.0, virial = 0.0, sum_fn = 0.0;
    int contacts = 0, sliding = 0;
    double* f = internal_force_.data();
    double* torque = s.torque.data();
    const HarmonicNormal normal = normal_;
    const double kt = s.kt;
    const bool frozen = s.limits_frozen;
    // In batches: the tangential states of a batch together, then its forces and sums in
    // list order (so the sums are those of a loop contact by contact).
    ContactBatch batch;
    // Inlined, so that the running sums stay in registers.
    auto flush = [&]() __attribute__((always_inline)) {
      tangential_forces<D>(batch.count, batch.xi0, batch.u, batch.w, batch.n, batch.inv_dist,
                           batch.limit, kt, frozen, batch.t);
      for (int k = 0; k < batch.count; ++k)
        if (!batch.sprung[k]) batch.t[k] = {};
      for (int k = 0; k < batch.count; ++k) {
        const int a = batch.a[k], b = batch.b[k];
        const Vec<D>& n = batch.n[k];
        const double fn = batch.fn[k];
        const TangentialForce<D>& t = batch.t[k];
        Vec<D> fa = fn * n + t.force;
        if (frozen) fa += t.transport_force;
        Eigen::Map<Vec<D>>(f + force_stride * a) += fa;
        Eigen::Map<Vec<D>>(f + force_stride * b) -= fa;
        // tau_i / R_i = tau_j / R_j = -n x f_t.
        const Rot<D> g = -normal_cross(n, t.force);
        RotMap(torque + R * a) += g;
        RotMap(torque + R * b) += g;
        const double w = spring_potential(kt, t.trial_length, batch.limit[k], t.sliding);
        if (batch.open[k]) {
          potential += w;
          continue;
        }
        const double e_normal = normal.energy(batch.overlap[k]);
        potential += e_normal + w;
        elastic += e_normal + 0.5 * kt * t.spring.squaredNorm();
        virial += fn * batch.dist[k];
        sum_fn += fn;
        ++contacts;
        sliding += t.sliding ? 1 : 0;
      }
      batch.count = 0;
    };
    const auto visit = [&](int index, const CompactPair& pair, const Vec<D>& n, double dist,
                           double overlap) {
      add_to_batch(batch, index, pair.i, pair.j, n, dist, overlap, normal.force(overlap));
      if (batch.count == tangential_batch) flush();
    };
    if (frozen) {
      // Springs whose contact opened within the step keep their frozen limit.
      for_each_pair(x, visit, [&](int index, const CompactPair& pair, const Vec<D>& n, double dist,
                                  double overlap) {
        if (s.slot[static_cast<std::size_t>(index)] < 0) return;
        add_to_batch(batch, index, pair.i, pair.j, n, dist, overlap, 0.0);
        batch.open[batch.count - 1] = true;
        if (batch.count == tangential_batch) flush();
      });
    } else {
      for_each_contact(x, visit);
    }
    flush();
    double* out = force.data();
    double* out_rot = out + static_cast<std::ptrdiff_t>(D) * particles_;
    for (int p = 0; p < particles_; ++p) {
      const int q = source_of(p);
      for (int k = 0; k < D; ++k) {
        out[D * q + k] = f[force_stride * p + k];
        f[force_stride * p + k] = 0.0;
      }
      for (int k = 0; k < R; ++k) {
        out_rot[R * q + k] = torque[R * p + k];
        torque[R * p + k] = 0.0;
      }
    }
    s.sliding_contacts = sliding;
    s.elastic_energy = elastic;
    totals_.energy = elastic;
    totals_.pressure = virial / (D * box_.volume());
    totals_.contacts = contacts;
    totals_.mean_normal_force = contacts > 0 ? sum_fn / contacts : 0.0;
    return potential;
  } else {
    (void)x;
    (void)force;
    return 0.0;
  }
}

template <int D, class T>
int System<D, T>::sliding_contacts() const {
  if constexpr (T::has_springs)
    return springs_.sliding_contacts;
  else
    return 0;
}

template <int D, class T>
double System<D, T>::max_block_norm(const Eigen::VectorXd& v) const {
  // The largest |block|^2 of `count` blocks of K entries from `offset` on.
  const auto largest_of = [&]<int K>(Eigen::Index offset, Eigen::Index count) {
    return parallel::max_over(count, [&](Eigen::Index begin, Eigen::Index end) {
      double largest = 0.0;
      for (Eigen::Index b = begin; b < end; ++b)
        largest = std::max(largest, v.template segment<K>(offset + K * b).squaredNorm());
      return largest;
    }, K);
  };
  const Eigen::Index positions = static_cast<Eigen::Index>(D) * particles_;
  double largest = largest_of.template operator()<D>(0, std::min<Eigen::Index>(v.size(), positions) / D);
  if constexpr (T::has_rotations) {
    constexpr int R = rotation_dofs<D>;
    largest = std::max(largest, largest_of.template operator()<R>(positions, (v.size() - positions) / R));
  }
  return std::sqrt(largest);
}

template <int D, class T>
std::vector<Contact<D>> System<D, T>::contacts(const Eigen::VectorXd& x) {
  std::vector<Contact<D>> out;
  if constexpr (T::has_springs) {
    // The rotations of x, gathered as evaluate does.
    Eigen::VectorXd unused;
    evaluate_frictional(x, unused);
  }
  for_each_contact(x, [&](int index, const CompactPair& pair, const Vec<D>& n, double dist,
                          double overlap) {
    const int i = input_index(pair.i), j = input_index(pair.j);
    Contact<D> c{i, j, n, dist, overlap, normal_.force(overlap)};
    if constexpr (T::has_springs) {
      const TangentialForce<D> t = contact_tangential(index, pair.i, pair.j, n, dist, c.normal_force);
      c.tangential_force = t.force;
      c.spring = t.spring;
      c.sliding = t.sliding;
    } else {
      (void)index;
    }
    // Reported with i < j in input numbering; n, f_t and the spring are those of i.
    if (j < i) {
      std::swap(c.i, c.j);
      c.normal = -c.normal;
      c.tangential_force = -c.tangential_force;
      c.spring = -c.spring;
    }
    out.push_back(c);
  });
  std::sort(out.begin(), out.end(), [](const Contact<D>& a, const Contact<D>& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  return out;
}

template <int D, class T>
void System<D, T>::freeze_limits(const Eigen::VectorXd& x)
  requires(T::has_springs)
{
  if constexpr (T::has_springs) {
    SpringState<D>& s = springs_;
    s.limit.assign(s.committed.size(), 0.0);
    const HarmonicNormal normal = normal_;
    for_each_contact(x, [&](int index, const CompactPair&, const Vec<D>&, double, double overlap) {
      const int slot = s.slot[static_cast<std::size_t>(index)];
      if (slot >= 0) s.limit[static_cast<std::size_t>(slot)] = s.mu * normal.force(overlap);
    });
    s.limits_frozen = true;
  } else {
    (void)x;
  }
}

template <int D, class T>
std::vector<StepContact<D>> System<D, T>::step_contacts(const Eigen::VectorXd& x)
  requires(T::has_springs)
{
  std::vector<StepContact<D>> out;
  if constexpr (T::has_springs) {
    Eigen::VectorXd unused;
    evaluate_frictional(x, unused);  // gathers the rotations of x
    const SpringState<D>& s = springs_;
    const auto visit = [&](int index, const CompactPair& pair, const Vec<D>& n, double dist,
                           double overlap) {
      const int slot = s.slot[static_cast<std::size_t>(index)];
      StepContact<D> c;
      c.i = input_index(pair.i);
      c.j = input_index(pair.j);
      c.separation = dist * n;
      c.displacement = relative_displacement(index, pair.i, pair.j);
      c.rotation = rotation_sum(pair.i, pair.j);
      c.sprung = slot >= 0;
      c.spring0 = c.sprung ? s.committed[static_cast<std::size_t>(slot)].xi : Vec<D>::Zero();
      c.reach = overlap + dist;
      c.limit = !c.sprung ? 0.0
                : s.limits_frozen ? s.limit[static_cast<std::size_t>(slot)]
                                  : s.mu * normal_.force(overlap);
      out.push_back(c);
    };
    if (s.limits_frozen) {
      for_each_pair(x, visit, [&](int index, const CompactPair& pair, const Vec<D>& n, double dist,
                                  double overlap) {
        if (s.slot[static_cast<std::size_t>(index)] >= 0) visit(index, pair, n, dist, overlap);
      });
    } else {
      for_each_contact(x, visit);
    }
    std::sort(out.begin(), out.end(), [](const StepContact<D>& a, const StepContact<D>& b) {
      return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
  } else {
    (void)x;
  }
  return out;
}

template <int D, class T>
Eigen::VectorXd System<D, T>::permuted(const Eigen::VectorXd& v, bool into_internal) const {
  constexpr int R = rotation_block;
  Eigen::VectorXd out(v.size());
  const Eigen::Index rotations = static_cast<Eigen::Index>(D) * particles_;
  for (int p = 0; p < particles_; ++p) {
    const int i = order_[static_cast<std::size_t>(p)];
    const int from = into_internal ? i : p, to = into_internal ? p : i;
    out.template segment<D>(D * to) = v.template segment<D>(D * from);
    if constexpr (R > 0)
      out.template segment<R>(rotations + R * to) = v.template segment<R>(rotations + R * from);
  }
  return out;
}

template <int D, class T>
Eigen::VectorXd System<D, T>::coordinates_of(const Packing<D>& packing) {
  Eigen::VectorXd x =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(D + rotation_block) * packing.size());
  for (int i = 0; i < packing.size(); ++i) x.template segment<D>(D * i) = packing.positions[i];
  return x;
}

template <int D, class T>
void System<D, T>::shear_box(double dgamma) {
  if (!std::isfinite(dgamma)) throw InputError(fmt::format("box shear step {} is not finite", dgamma));
  box_.shear += dgamma;
  if (box_.shear > 0.5) box_.shear -= 1.0;
  if (box_.shear < -0.5) box_.shear += 1.0;
  const double d_max = 2.0 * *std::max_element(radii_.begin(), radii_.end());
  const double width = box_.width();
  if (width <= 2.0 * d_max)
    throw InputError(fmt::format("box width {:.6g} at shear {:.6g} is not larger than twice the largest "
                                 "diameter {:.6g}; use more particles", width, box_.shear, d_max));
  skin_ = std::min(skin_, 0.5 * width - d_max - 1e-12 * width);
  inner_skin_ = std::min(inner_skin_, skin_);
  if constexpr (T::has_springs) springs_.step_shear += dgamma;
  list_needs_build_ = true;
}

template <int D, class T>
void System<D, T>::store_state(const Eigen::VectorXd& x, Packing<D>& packing) {
  if constexpr (T::has_springs) {
    std::vector<SpringRecord<D>> committed;
    for (const auto& c : contacts(x)) committed.push_back({c.i, c.j, c.spring});
    packing.springs = std::move(committed);
  }
  store_positions(x, packing);
}

template <int D, class T>
void System<D, T>::store_positions(const Eigen::VectorXd& x, Packing<D>& packing) const {
  packing.positions.resize(static_cast<std::size_t>(particles_));
  for (int i = 0; i < particles_; ++i)
    packing.positions[i] = box_.wrap(x.template segment<D>(D * i));
}

template class System<2>;
template class System<3>;
template class System<2, SpringTangential>;
template class System<3, SpringTangential>;

}  // namespace loosepack
