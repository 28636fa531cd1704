#pragma once
// Damped granular molecular dynamics, for one place only: the quench of the preparation
// (`--prep quench --prep-relaxation md`), a dynamical event in the published protocol.
// Every strain step stays quasistatic.
//
// The contact is the linear spring-dashpot of LAMMPS's gran/hooke/history: f_n = k_n delta
// - m_eff gamma_n v_n along n; a tangential spring xi integrated every time step from first
// touch (carried onto the current tangent plane at its length, then xi += v_t dt), f_t =
// -k_t xi - m_eff gamma_t v_t, projected onto |f_t| <= mu |f_n| with the spring set back to
// match (xi = -(f_t + m_eff gamma_t v_t) / k_t). Unit masses, moments of inertia of solid
// spheres (2/5 m R^2) or discs (1/2 m R^2); velocity Verlet with the forces at the half-step
// velocities; a weak drag -gamma_v m v on every particle and -gamma_v I omega on its spin
// (LAMMPS's fix langevin at zero temperature with omega yes and damp 1 / gamma_v).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "loosepack/core/packing.hpp"

namespace loosepack::md {

struct Options {
  double time_step = 0.0;      // 0: stable_time_step_fraction of the stiffest contact's bound
  double restitution = 0.0;    // normal coefficient of restitution e_n in [0, 1]: sets gamma_n
  double tangential_damping_ratio = 1.0;  // gamma_t / gamma_n
  double drag = 1e-3;          // gamma_v, in units of sqrt(k_n / m), on velocities and spins
  // At rest: kinetic energy below kinetic_tol of the elastic energy (an absolute level
  // would be loose near jamming and slow far from it: at 1e-14 per particle, 3D N = 256,
  // mu = 1 took up to 2e5 steps per decompression step with residuals already at 1e-7).
  double kinetic_tol = 1e-6;
  double residual_tol = 1e-3;  // and max generalised force over the mean normal force
  long max_steps = 2'000'000;
  long check_every = 100;      // steps between tests of the stopping rule and progress reports

  // True when every field is in range; otherwise names the first bad one in *why.
  bool is_valid(std::string* why) const;
};

// The fraction of the stability bound 2 / omega_max taken as the default time step: about
// 50 steps per contact duration pi / omega_max, as granular MD usually takes (at 0.1, with
// 16, a bounce at e = 0.5 measured 0.479).
inline constexpr double stable_time_step_fraction = 0.03;

// Damping rate gamma_n (1 / time) of a linear dashpot with restitution e between two unit
// masses of stiffness kn: gamma = 2 omega_0 (-ln e) / sqrt(pi^2 + ln^2 e), omega_0 =
// sqrt(kn / m_eff); critical (2 omega_0) at e = 0, none at e = 1.
double normal_damping(double kn, double restitution);

// Largest stable time step of velocity Verlet for the stiffest single contact between unit
// masses: 2 / omega_max, omega_max the higher of the pair's normal frequency sqrt(k_n /
// m_eff) and, with friction, the tangential frequency of the contact point, sqrt(k_t (1/m_i
// + 1/m_j + R_i^2/I_i + R_j^2/I_j)), independent of the radii.
double stability_bound(int dim, double kn, double kt, bool frictional);

// Empty if the options' time step (0: the default) is below that bound, else why not.
std::string time_step_error(const Options& options, int dim, double kn, double kt, bool frictional);

struct Progress {
  long step = 0;
  double time = 0.0;
  double kinetic_per_particle = 0.0;  // translations and rotations
  double elastic_per_particle = 0.0;  // k_n delta^2 / 2 + k_t |xi|^2 / 2
  double residual = 0.0;  // max |f| (and |tau| / R) over the mean normal force
  double pressure = 0.0;
  int contacts = 0;
};

struct Summary {
  bool converged = false;  // kinetic energy and residual below their thresholds
  std::string ending;      // "converged", "step budget exhausted" or "stopped"
  long steps = 0;
  double time_step = 0.0;
  double gamma_n = 0.0;
  Progress last;
  double wall_seconds = 0.0;
};

// Returning false stops the run (its state is kept).
using Callback = std::function<bool(const Progress&)>;

// The integrator itself, for runs and for tests that drive it step by step.
template <int D>
class Integrator {
 public:
  // From the packing's positions at rest; its springs, if any, are the starting springs of
  // their contacts. Throws InputError on bad options, including a time step at or above
  // the stability bound.
  Integrator(const Packing<D>& packing, const Options& options);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  void step();
  // Measures the state after the last step (kinetic energy, residual, pressure, contacts).
  Progress measure() const;
  // Kinetic plus elastic energy (k_n delta^2 / 2 + k_t |xi|^2 / 2) at the last evaluation.
  double total_energy() const;

  double time_step() const;
  double gamma_n() const;
  long steps() const;
  std::vector<Vec<D>>& velocities();
  std::vector<Rot<D>>& angular_velocities();
  const std::vector<Vec<D>>& positions() const;  // unwrapped
  // Constant forces added to every evaluation (for tests: loads, pushes).
  std::vector<Vec<D>>& external_forces();
  // Each closed contact's normal and tangential force on i (i < j) at the last evaluation.
  struct ContactForce {
    int i, j;
    double normal;  // along n, from j to i; the dashpot included
    Vec<D> tangential;
  };
  std::vector<ContactForce> contact_forces() const;

  // The packing at the current state: positions wrapped into the box, and the springs of
  // the contacts touching (in their tangent planes, within the Coulomb cone).
  void store(Packing<D>& packing) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs damped MD from the packing's positions at rest until its kinetic energy per particle
// and residual are below their tolerances (or the step budget is spent, or the callback
// says stop); the packing then holds the end state (Integrator::store).
template <int D>
Summary run(Packing<D>& packing, const Options& options, const Callback& progress = {});

}  // namespace loosepack::md
