#include "loosepack/protocol/jamming_point.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace loosepack {

double LineFit::root_err() const {
  const double shift = offset / slope;  // root = x_mean - shift
  return std::sqrt(offset_err * offset_err + shift * shift * slope_err * slope_err) / std::abs(slope);
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  const auto n = x.size();
  f.points = static_cast<int>(n);
  if (n < 2) return f;
  f.x_mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double y_mean = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (x[k] - f.x_mean) * (x[k] - f.x_mean);
    sxy += (x[k] - f.x_mean) * (y[k] - y_mean);
  }
  f.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  f.offset = y_mean;
  if (n > 2 && sxx > 0.0) {
    double rss = 0.0;
    for (std::size_t k = 0; k < n; ++k) rss += std::pow(y[k] - f.at(x[k]), 2);
    const double sigma2 = rss / static_cast<double>(n - 2);
    f.slope_err = std::sqrt(sigma2 / sxx);
    f.offset_err = std::sqrt(sigma2 / n);
  }
  return f;
}

JammingPointFit fit_jamming_point(const std::vector<JammedSample>& states, double pressure_max,
                                  int min_points) {
  JammingPointFit fit;
  std::vector<JammedSample> window;
  for (const auto& s : states)
    if (s.pressure > 0.0 && s.pressure <= pressure_max) window.push_back(s);
  if (static_cast<int>(window.size()) < min_points) {
    // No state is that close to jamming (a frictional packing collapses at finite
    // pressure): fit from the lowest pressure up to fallback_pressure_span times it, and
    // over at least min_points states, so that the extrapolation spans a range of phi.
    window.clear();
    for (const auto& s : states)
      if (s.pressure > 0.0) window.push_back(s);
    std::sort(window.begin(), window.end(),
              [](const auto& a, const auto& b) { return a.pressure < b.pressure; });
    std::size_t keep = std::min<std::size_t>(window.size(), static_cast<std::size_t>(min_points));
    if (!window.empty())
      while (keep < window.size() &&
             window[keep].pressure <= fallback_pressure_span * window.front().pressure)
        ++keep;
    window.resize(keep);
  }
  fit.points = static_cast<int>(window.size());
  if (fit.points < 3) return fit;
  std::vector<double> phi, p, z, sqrt_p;
  fit.window_phi_min = fit.window_phi_max = window.front().phi;
  for (const auto& s : window) {
    phi.push_back(s.phi);
    p.push_back(s.pressure);
    z.push_back(s.z);
    sqrt_p.push_back(std::sqrt(s.pressure));
    fit.window_pressure_max = std::max(fit.window_pressure_max, s.pressure);
    fit.window_phi_min = std::min(fit.window_phi_min, s.phi);
    fit.window_phi_max = std::max(fit.window_phi_max, s.phi);
  }
  const LineFit pressure_line = fit_line(phi, p);
  if (!(pressure_line.slope > 0.0)) return fit;
  fit.phi_c = pressure_line.root();
  fit.phi_c_err = pressure_line.root_err();
  fit.pressure_slope = pressure_line.slope;
  const LineFit z_line = fit_line(sqrt_p, z);
  fit.z_c = z_line.at(0.0);
  // Intercept error at sqrt(p) = 0, away from the centroid.
  fit.z_c_err = std::hypot(z_line.offset_err, z_line.slope_err * z_line.x_mean);
  fit.z_slope = z_line.slope;
  fit.ok = true;
  return fit;
}

}  // namespace loosepack
