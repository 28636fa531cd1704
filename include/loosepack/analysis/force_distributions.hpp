#pragma once
// Distributions of contact forces at a state: P(f_n / <f_n>), P(f_t / <f_t>) and P(zeta)
// over the contacts between non-rattlers, as CSV histograms.
#include <string>
#include <utility>
#include <vector>

#include "loosepack/core/packing.hpp"

namespace loosepack {

// (file name, CSV) pairs: force_fn.csv always, force_ft.csv and zeta.csv with friction.
template <int D>
std::vector<std::pair<std::string, std::string>> force_distribution_csvs(const Packing<D>& p);

}  // namespace loosepack
