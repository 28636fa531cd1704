#include "loosepack/io/packing_output.hpp"

#include <algorithm>

#include "loosepack/analysis/contact_statistics.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"

namespace loosepack {

namespace {

// The contacts of p at its positions with the state's own springs (the committed ones).
template <int D, class T>
nlohmann::json state_with_contacts(const Packing<D>& p) {
  System<D, T> system(p);
  const Eigen::VectorXd x = System<D, T>::coordinates_of(p);
  Eigen::VectorXd force;
  system.evaluate(x, force);
  std::vector<SpringRecord<D>> springs = p.springs;
  const auto before = [](const SpringRecord<D>& a, const SpringRecord<D>& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  };
  std::sort(springs.begin(), springs.end(), before);
  std::vector<ContactReport<D>> reports;
  for (const auto& c : system.contacts(x)) {
    ContactReport<D> r;
    r.i = c.i;
    r.j = c.j;
    r.fn = c.normal_force;
    if constexpr (T::has_springs) {
      r.ft = c.tangential_force;
      // The spring as committed, bit for bit (c.spring is it carried onto the same plane).
      const SpringRecord<D> key{c.i, c.j, Vec<D>::Zero()};
      const auto it = std::lower_bound(springs.begin(), springs.end(), key, before);
      const bool listed = it != springs.end() && it->i == c.i && it->j == c.j;
      r.spring = listed ? it->spring : Vec<D>::Zero();
      r.sliding = fully_mobilised(mobilisation(c.tangential_force.norm(), c.normal_force, p.mu));
    }
    reports.push_back(r);
  }
  return state_to_json(p, system.totals().pressure, reports);
}

}  // namespace

template <int D>
nlohmann::json packing_state_json(const Packing<D>& p) {
  if (p.frictional()) return state_with_contacts<D, SpringTangential>(p);
  return state_with_contacts<D, NoTangential>(p);
}

template <int D>
void write_packing_state(const std::filesystem::path& path, const Packing<D>& p) {
  write_file_atomically(path, format_state(packing_state_json(p)));
}

template nlohmann::json packing_state_json<2>(const Packing<2>&);
template nlohmann::json packing_state_json<3>(const Packing<3>&);
template void write_packing_state<2>(const std::filesystem::path&, const Packing<2>&);
template void write_packing_state<3>(const std::filesystem::path&, const Packing<3>&);

}  // namespace loosepack
