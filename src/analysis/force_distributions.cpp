#include "loosepack/analysis/force_distributions.hpp"

#include "loosepack/analysis/contact_statistics.hpp"
#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/energy/system.hpp"

namespace loosepack {

namespace {

constexpr int force_bins = 50;
constexpr double force_range = 5.0;  // in units of the mean
constexpr int zeta_bins = 20;

template <int D, class T>
std::vector<std::pair<std::string, std::string>> distributions(const Packing<D>& p) {
  System<D, T> system(p);
  const Eigen::VectorXd x = System<D, T>::coordinates_of(p);
  const auto contacts = system.contacts(x);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& c : contacts) pairs.emplace_back(c.i, c.j);
  const bool frictional = T::has_springs && p.mu > 0.0;
  const auto coordination = find_rattlers(p.size(), pairs, rattler_min_contacts(D, frictional));
  std::vector<double> fn, ft, zeta;
  for (const auto& c : contacts) {
    if (coordination.rattler[static_cast<std::size_t>(c.i)] ||
        coordination.rattler[static_cast<std::size_t>(c.j)])
      continue;
    fn.push_back(c.normal_force);
    ft.push_back(c.tangential_force.norm());
    zeta.push_back(mobilisation(ft.back(), c.normal_force, p.mu));
  }
  const auto normalised = [](std::vector<double> v) {
    double mean = 0.0;
    for (double e : v) mean += e;
    mean = v.empty() ? 0.0 : mean / static_cast<double>(v.size());
    for (double& e : v) e = mean > 0.0 ? e / mean : 0.0;
    return v;
  };
  std::vector<std::pair<std::string, std::string>> out;
  out.emplace_back("force_fn.csv",
                   histogram_csv(make_histogram(normalised(fn), 0.0, force_range, force_bins, false)));
  if (frictional) {
    out.emplace_back("force_ft.csv",
                     histogram_csv(make_histogram(normalised(ft), 0.0, force_range, force_bins, false)));
    out.emplace_back("zeta.csv", histogram_csv(make_histogram(zeta, 0.0, 1.0, zeta_bins, true)));
  }
  return out;
}

}  // namespace

template <int D>
std::vector<std::pair<std::string, std::string>> force_distribution_csvs(const Packing<D>& p) {
  if (p.frictional()) return distributions<D, SpringTangential>(p);
  return distributions<D, NoTangential>(p);
}

template std::vector<std::pair<std::string, std::string>> force_distribution_csvs<2>(const Packing<2>&);
template std::vector<std::pair<std::string, std::string>> force_distribution_csvs<3>(const Packing<3>&);

}  // namespace loosepack
