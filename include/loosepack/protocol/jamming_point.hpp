#pragma once
// Extrapolation to the jamming point (DESIGN.md section 4.3): p = a (phi - phi_c) and
// z = z_c + b p^(1/2), both fitted by least squares over the jammed states of small p.
#include <vector>

namespace loosepack {

// Ordinary least squares y = slope (x - x_mean) + offset, with standard errors.
struct LineFit {
  double slope = 0.0;
  double offset = 0.0;  // value at x_mean
  double x_mean = 0.0;
  double slope_err = 0.0;
  double offset_err = 0.0;
  int points = 0;

  double at(double x) const { return offset + slope * (x - x_mean); }
  double root() const { return x_mean - offset / slope; }
  double root_err() const;  // first-order propagation; slope and offset are uncorrelated
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

struct JammedSample {
  double phi;
  double pressure;
  double z;
};

struct JammingPointFit {
  double phi_c = 0.0, phi_c_err = 0.0;
  double z_c = 0.0, z_c_err = 0.0;
  double pressure_slope = 0.0;  // a in p = a (phi - phi_c)
  double z_slope = 0.0;         // b in z = z_c + b p^(1/2)
  double window_pressure_max = 0.0;  // states with p <= this were fitted
  double window_phi_min = 0.0, window_phi_max = 0.0;
  int points = 0;
  bool ok = false;  // false when fewer than three states were available
};

// Fits over the states with p <= pressure_max; if fewer than min_points qualify, over the
// states with p <= fallback_pressure_span x the lowest pressure, and at least the
// min_points of lowest pressure.
inline constexpr double fallback_pressure_span = 5.0;
JammingPointFit fit_jamming_point(const std::vector<JammedSample>& states, double pressure_max,
                                  int min_points = 4);

}  // namespace loosepack
