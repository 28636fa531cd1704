#pragma once
// Harmonic normal contact (DESIGN.md section 2): f_n = k_n delta, energy k_n delta^2 / 2.

namespace loosepack {

struct HarmonicNormal {
  double kn = 1.0;

  double force(double overlap) const { return kn * overlap; }
  double energy(double overlap) const { return 0.5 * kn * overlap * overlap; }
  double stiffness() const { return kn; }
};

}  // namespace loosepack
