#include "loosepack/analysis/contact_statistics.hpp"

#include <cmath>

#include <fmt/format.h>

namespace loosepack {

MobilisationSummary summarise_mobilisation(const std::vector<double>& zeta) {
  MobilisationSummary s;
  if (zeta.empty()) return s;
  int sliding = 0;
  double sum = 0.0;
  for (double z : zeta) {
    sum += z;
    sliding += z >= sliding_zeta ? 1 : 0;
    s.mobilised += fully_mobilised(z) ? 1 : 0;
  }
  s.sliding_fraction = static_cast<double>(sliding) / static_cast<double>(zeta.size());
  s.mean_zeta = sum / static_cast<double>(zeta.size());
  return s;
}

Histogram make_histogram(const std::vector<double>& values, double low, double high, int bins,
                         bool include_high) {
  Histogram h;
  h.low = low;
  h.high = high;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  const double width = (high - low) / bins;
  for (double v : values) {
    ++h.total;
    if (v >= high) {
      if (include_high)
        ++h.counts.back();
      else
        ++h.overflow;
      continue;
    }
    const int b = std::max(0, static_cast<int>(std::floor((v - low) / width)));
    ++h.counts[static_cast<std::size_t>(std::min(b, bins - 1))];
  }
  return h;
}

std::string histogram_csv(const Histogram& h) {
  std::string out = "bin_low,bin_high,count,density\n";
  const int bins = static_cast<int>(h.counts.size());
  const double width = (h.high - h.low) / bins;
  for (int b = 0; b < bins; ++b) {
    const long c = h.counts[static_cast<std::size_t>(b)];
    const double density = h.total > 0 ? static_cast<double>(c) / (static_cast<double>(h.total) * width) : 0.0;
    out += fmt::format("{},{},{},{}\n", h.low + b * width, h.low + (b + 1) * width, c, density);
  }
  if (h.overflow > 0) out += fmt::format("{},inf,{},\n", h.high, h.overflow);
  return out;
}

}  // namespace loosepack
