#include "loosepack/io/packing_output.hpp"

#include "loosepack/energy/system.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"

namespace loosepack {

template <int D>
nlohmann::json packing_state_json(const Packing<D>& p) {
  System<D> system(p);
  const Eigen::VectorXd x = System<D>::coordinates_of(p);
  Eigen::VectorXd force;
  system.evaluate(x, force);
  std::vector<ContactReport<D>> reports;
  for (const auto& c : system.contacts(x)) {
    ContactReport<D> r;
    r.i = c.i;
    r.j = c.j;
    r.fn = c.normal_force;
    reports.push_back(r);
  }
  return state_to_json(p, system.totals().pressure, reports);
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
