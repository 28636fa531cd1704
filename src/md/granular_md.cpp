#include "loosepack/md/granular_md.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "loosepack/contact/tangential.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/neighbor/verlet_list.hpp"

namespace loosepack::md {

namespace {
constexpr double skin = 0.4;  // lengths: the shared scenes have unit smallest diameter
constexpr double unit_mass = 1.0;
constexpr double pair_mass = 0.5 * unit_mass;  // m_i m_j / (m_i + m_j)

// I / (m R^2) of a solid sphere (3D) or disc (2D).
template <int D>
constexpr double inertia_factor = D == 3 ? 0.4 : 0.5;
}  // namespace

bool Options::is_valid(std::string* why) const {
  const auto bad = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(std::isfinite(time_step) && time_step >= 0.0))
    return bad(fmt::format("time step must be >= 0 (0: default), got {}", time_step));
  if (!(restitution >= 0.0 && restitution <= 1.0))
    return bad(fmt::format("restitution must be in [0, 1], got {}", restitution));
  if (!(std::isfinite(tangential_damping_ratio) && tangential_damping_ratio >= 0.0))
    return bad(fmt::format("tangential damping ratio must be >= 0, got {}", tangential_damping_ratio));
  if (!(std::isfinite(drag) && drag >= 0.0)) return bad(fmt::format("drag must be >= 0, got {}", drag));
  if (!(std::isfinite(kinetic_tol) && kinetic_tol > 0.0))
    return bad(fmt::format("kinetic tolerance must be > 0, got {}", kinetic_tol));
  if (!(std::isfinite(residual_tol) && residual_tol > 0.0))
    return bad(fmt::format("residual tolerance must be > 0, got {}", residual_tol));
  if (max_steps <= 0) return bad(fmt::format("max steps must be > 0, got {}", max_steps));
  if (check_every <= 0) return bad(fmt::format("check interval must be > 0, got {}", check_every));
  return true;
}

double normal_damping(double kn, double restitution) {
  const double omega0 = std::sqrt(kn / pair_mass);
  if (restitution <= 0.0) return 2.0 * omega0;
  if (restitution >= 1.0) return 0.0;
  const double log_e = std::log(restitution);
  return 2.0 * omega0 * -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

double stability_bound(int dim, double kn, double kt, bool frictional) {
  double omega2 = kn / pair_mass;
  if (frictional) {
    const double rotation_inverse = 1.0 / (dim == 3 ? inertia_factor<3> : inertia_factor<2>);
    omega2 = std::max(omega2, kt * (2.0 + 2.0 * rotation_inverse) / unit_mass);
  }
  return 2.0 / std::sqrt(omega2);
}

std::string time_step_error(const Options& options, int dim, double kn, double kt, bool frictional) {
  const double bound = stability_bound(dim, kn, kt, frictional);
  if (options.time_step < bound) return {};
  return fmt::format("md time step {} is at or above the stability bound {:.6g} of the stiffest "
                     "contact (2 / omega_max)",
                     options.time_step, bound);
}

template <int D>
struct Integrator<D>::Impl {
  Box<D> box;
  int n = 0;
  bool frictional = false;
  double kn = 1.0, kt = 1.0, mu = 0.0;
  double dt = 0.0, gamma_n = 0.0, gamma_t = 0.0, drag = 0.0;
  long steps = 0;
  std::vector<double> radius, inertia;
  std::vector<Vec<D>> x, v, force, external, x_at_build;
  std::vector<Rot<D>> w, torque;
  // Springs follow the list's pairs (sorted by (i, j)); touching marks a contact closed at
  // the last evaluation, whose spring carries over to the next.
  VerletList<D> list;
  std::vector<Vec<D>> spring, tangential;
  std::vector<double> normal, overlap;
  std::vector<char> touching;
  double normal_force_sum = 0.0, virial = 0.0, elastic = 0.0;
  int contacts = 0;

  // Rebuilds the list and carries the springs of the touching contacts over to it.
  void build(std::vector<SpringRecord<D>> kept) {
    const auto& old_pairs = list.pairs();
    for (std::size_t k = 0; k < touching.size(); ++k)
      if (touching[k]) kept.push_back({old_pairs[k].i, old_pairs[k].j, spring[k]});
    std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
      return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
    std::vector<double> flat(static_cast<std::size_t>(D * n));
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < D; ++d) flat[static_cast<std::size_t>(D * i + d)] = x[static_cast<std::size_t>(i)][d];
    list.build(box, flat.data(), radius, skin);
    const auto& pairs = list.pairs();
    spring.assign(pairs.size(), Vec<D>::Zero());
    tangential.assign(pairs.size(), Vec<D>::Zero());
    normal.assign(pairs.size(), 0.0);
    overlap.assign(pairs.size(), 0.0);
    touching.assign(pairs.size(), 0);
    std::size_t a = 0;
    for (std::size_t k = 0; k < pairs.size() && a < kept.size(); ++k) {
      const auto before = [&](const SpringRecord<D>& s) {
        return s.i < pairs[k].i || (s.i == pairs[k].i && s.j < pairs[k].j);
      };
      while (a < kept.size() && before(kept[a])) ++a;
      if (a < kept.size() && kept[a].i == pairs[k].i && kept[a].j == pairs[k].j) {
        spring[k] = kept[a].spring;
        touching[k] = 1;
      }
    }
    x_at_build = x;
  }

  double kinetic_energy() const {
    double kinetic = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      kinetic += 0.5 * unit_mass * v[u].squaredNorm();
      if (frictional) kinetic += 0.5 * inertia[u] * w[u].squaredNorm();
    }
    return kinetic;
  }

  bool list_stale() const {
    double largest = 0.0;
    for (int i = 0; i < n; ++i)
      largest = std::max(largest, (x[static_cast<std::size_t>(i)] - x_at_build[static_cast<std::size_t>(i)]).squaredNorm());
    return 4.0 * largest >= skin * skin;  // a particle moved skin / 2
  }

  void evaluate() {
    force = external;
    std::fill(torque.begin(), torque.end(), Rot<D>::Zero());
    normal_force_sum = virial = elastic = 0.0;
    contacts = 0;
    const auto& pairs = list.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto ui = static_cast<std::size_t>(pairs[k].i), uj = static_cast<std::size_t>(pairs[k].j);
      const Vec<D> r = x[ui] - x[uj] + pairs[k].shift;
      const double reach = radius[ui] + radius[uj];
      const double r2 = r.squaredNorm();
      if (r2 >= reach * reach || r2 == 0.0) {
        touching[k] = 0;
        spring[k].setZero();
        continue;
      }
      const double dist = std::sqrt(r2);
      const Vec<D> nrm = r / dist;
      const double delta = reach - dist;
      const Vec<D> vr = v[ui] - v[uj];
      const double vn = vr.dot(nrm);
      const double fn = kn * delta - pair_mass * gamma_n * vn;
      Vec<D> f = fn * nrm;
      Vec<D> ft = Vec<D>::Zero();
      if (frictional) {
        const Rot<D> w_sum = radius[ui] * w[ui] + radius[uj] * w[uj];
        const Vec<D> vt = vr - vn * nrm - rotation_cross(w_sum, nrm);
        Vec<D> xi = Vec<D>::Zero();
        if (touching[k]) {
          // Carried onto the current tangent plane at its length (DESIGN.md section 2).
          xi = spring[k];
          const double length = xi.norm();
          xi -= xi.dot(nrm) * nrm;
          const double in_plane = xi.norm();
          xi = in_plane > 0.0 ? Vec<D>(xi * (length / in_plane)) : Vec<D>::Zero();
        }
        xi += vt * dt;
        ft = -kt * xi - pair_mass * gamma_t * vt;
        const double limit = mu * std::abs(fn);
        const double ft_norm = ft.norm();
        if (ft_norm > limit) {
          ft *= limit / ft_norm;
          xi = -(ft + pair_mass * gamma_t * vt) / kt;
        }
        spring[k] = xi;
        f += ft;
        const Rot<D> tau = -normal_cross(nrm, ft);
        torque[ui] += radius[ui] * tau;
        torque[uj] += radius[uj] * tau;
        elastic += 0.5 * kt * xi.squaredNorm();
      }
      touching[k] = 1;
      normal[k] = fn;
      tangential[k] = ft;
      overlap[k] = delta;
      force[ui] += f;
      force[uj] -= f;
      ++contacts;
      normal_force_sum += kn * delta;
      virial += kn * delta * dist;
      elastic += 0.5 * kn * delta * delta;
    }
    // On rotations too: rolling modes and free spins carry kinetic energy that no dashpot
    // reaches (with drag on translations alone, 3D N = 256 at mu = 1 took 3e5-4.5e5 steps per
    // decompression step to come to rest).
    if (drag > 0.0)
      for (int i = 0; i < n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        force[u] -= drag * unit_mass * v[u];
        if (frictional) torque[u] -= drag * inertia[u] * w[u];
      }
  }
};

template <int D>
Integrator<D>::Integrator(const Packing<D>& packing, const Options& options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("invalid MD options: " + why);
  Impl& m = *impl_;
  m.box = packing.box;
  m.n = packing.size();
  m.frictional = packing.mu > 0.0;
  m.kn = packing.kn;
  m.kt = packing.kt;
  m.mu = packing.mu;
  if (const std::string error = time_step_error(options, D, m.kn, m.kt, m.frictional); !error.empty())
    throw InputError(error);
  m.dt = options.time_step > 0.0 ? options.time_step
                                 : stable_time_step_fraction * stability_bound(D, m.kn, m.kt, m.frictional);
  m.gamma_n = normal_damping(m.kn, options.restitution);
  m.gamma_t = options.tangential_damping_ratio * m.gamma_n;
  m.drag = options.drag;
  const auto un = static_cast<std::size_t>(m.n);
  m.radius.resize(un);
  m.inertia.resize(un);
  for (std::size_t i = 0; i < un; ++i) {
    m.radius[i] = 0.5 * packing.diameters[i];
    m.inertia[i] = inertia_factor<D> * unit_mass * m.radius[i] * m.radius[i];
  }
  m.x = packing.positions;
  m.v.assign(un, Vec<D>::Zero());
  m.external.assign(un, Vec<D>::Zero());
  m.w.assign(un, Rot<D>::Zero());
  m.torque.assign(un, Rot<D>::Zero());
  m.build(m.frictional ? packing.springs : std::vector<SpringRecord<D>>{});
  m.evaluate();
}

template <int D>
Integrator<D>::~Integrator() = default;

template <int D>
void Integrator<D>::step() {
  Impl& m = *impl_;
  const double half = 0.5 * m.dt / unit_mass;
  for (int i = 0; i < m.n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    m.v[u] += half * m.force[u];
    m.x[u] += m.dt * m.v[u];
    if (m.frictional) m.w[u] += (0.5 * m.dt / m.inertia[u]) * m.torque[u];
  }
  if (m.list_stale()) m.build({});
  m.evaluate();
  for (int i = 0; i < m.n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    m.v[u] += half * m.force[u];
    if (m.frictional) m.w[u] += (0.5 * m.dt / m.inertia[u]) * m.torque[u];
  }
  ++m.steps;
}

template <int D>
Progress Integrator<D>::measure() const {
  const Impl& m = *impl_;
  Progress p;
  double largest = 0.0;
  for (int i = 0; i < m.n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    double block = (m.force[u] - m.external[u]).squaredNorm();
    if (m.frictional) block += (m.torque[u] / m.radius[u]).squaredNorm();
    largest = std::max(largest, block);
  }
  p.step = m.steps;
  p.time = m.steps * m.dt;
  p.kinetic_per_particle = m.kinetic_energy() / m.n;
  p.elastic_per_particle = m.elastic / m.n;
  const double mean_fn = m.contacts > 0 ? m.normal_force_sum / m.contacts : 0.0;
  p.residual = mean_fn > 0.0 ? std::sqrt(largest) / mean_fn : 0.0;
  p.pressure = m.virial / (D * m.box.volume());
  p.contacts = m.contacts;
  return p;
}

template <int D>
double Integrator<D>::total_energy() const {
  return impl_->kinetic_energy() + impl_->elastic;
}

template <int D>
double Integrator<D>::time_step() const { return impl_->dt; }
template <int D>
double Integrator<D>::gamma_n() const { return impl_->gamma_n; }
template <int D>
long Integrator<D>::steps() const { return impl_->steps; }
template <int D>
std::vector<Vec<D>>& Integrator<D>::velocities() { return impl_->v; }
template <int D>
std::vector<Rot<D>>& Integrator<D>::angular_velocities() { return impl_->w; }
template <int D>
const std::vector<Vec<D>>& Integrator<D>::positions() const { return impl_->x; }
template <int D>
std::vector<Vec<D>>& Integrator<D>::external_forces() { return impl_->external; }

template <int D>
std::vector<typename Integrator<D>::ContactForce> Integrator<D>::contact_forces() const {
  const Impl& m = *impl_;
  std::vector<ContactForce> out;
  const auto& pairs = m.list.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (m.touching[k]) out.push_back({pairs[k].i, pairs[k].j, m.normal[k], m.tangential[k]});
  return out;
}

template <int D>
void Integrator<D>::store(Packing<D>& packing) const {
  const Impl& m = *impl_;
  for (int i = 0; i < m.n; ++i)
    packing.positions[static_cast<std::size_t>(i)] = m.box.wrap(m.x[static_cast<std::size_t>(i)]);
  packing.springs.clear();
  if (!m.frictional) return;
  const auto& pairs = m.list.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (m.touching[k]) packing.springs.push_back({pairs[k].i, pairs[k].j, m.spring[k]});
}

template <int D>
Summary run(Packing<D>& packing, const Options& options, const Callback& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Integrator<D> md(packing, options);
  Summary summary;
  summary.time_step = md.time_step();
  summary.gamma_n = md.gamma_n();
  summary.ending = "step budget exhausted";
  for (long step = 1; step <= options.max_steps; ++step) {
    md.step();
    if (step % options.check_every != 0 && step != options.max_steps) continue;
    const Progress state = md.measure();
    summary.steps = step;
    summary.last = state;
    if (!std::isfinite(state.kinetic_per_particle) || !std::isfinite(state.residual))
      throw RunError(fmt::format("MD diverged at step {} (time step {})", step, md.time_step()));
    const bool at_rest =
        state.kinetic_per_particle < options.kinetic_tol * state.elastic_per_particle &&
        state.residual < options.residual_tol;
    if (at_rest) {
      summary.converged = true;
      summary.ending = "converged";
      break;
    }
    if (progress && !progress(state)) {
      summary.ending = "stopped";
      break;
    }
  }
  md.store(packing);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

template class Integrator<2>;
template class Integrator<3>;
template Summary run<2>(Packing<2>&, const Options&, const Callback&);
template Summary run<3>(Packing<3>&, const Options&, const Callback&);

}  // namespace loosepack::md
