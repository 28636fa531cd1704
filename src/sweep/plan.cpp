#include "loosepack/sweep/plan.hpp"

#include <algorithm>
#include <regex>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/shell_quote.hpp"
#include "loosepack/protocol/decompression.hpp"

namespace loosepack::sweep {

Scene parse_scene(const std::string& text) {
  static const std::regex form(R"(([23])d-n([0-9]{1,9}))");
  std::smatch m;
  if (!std::regex_match(text, m, form) || std::stoi(m[2]) < 2)
    throw InputError(fmt::format("scene must be 2d-nN or 3d-nN with N >= 2, got '{}'", text));
  return {std::stoi(m[1]), std::stoi(m[2])};
}

std::string to_string(const Scene& scene) { return fmt::format("{}d-n{}", scene.dim, scene.n); }

namespace {

// "reset=5" -> "reset5": folder names free of '='.
std::string history_label(const std::string& history) {
  std::string label = history;
  label.erase(std::remove(label.begin(), label.end(), '='), label.end());
  return label;
}

}  // namespace

std::vector<Task> tasks_of(const Plan& plan, const std::filesystem::path& out) {
  if (plan.mus.empty() || plan.seeds.empty() || plan.scenes.empty() || plan.preps.empty() ||
      plan.histories.empty())
    throw InputError("a sweep needs at least one mu, seed, scene, prep and history");
  struct Key {
    Scene scene;
    double mu;
    std::string prep, history;
    std::uint64_t seed;
  };
  std::vector<Key> keys;
  for (const auto& scene : plan.scenes)
    for (double mu : plan.mus)
      for (const auto& prep : plan.preps)
        for (const auto& history : plan.histories)
          for (auto seed : plan.seeds) {
            DecompressionConfig c;
            c.dim = scene.dim;
            c.n = scene.n;
            c.mu = mu;
            c.seed = seed;
            c.phi_init = default_phi_init(scene.dim);
            c.prep = prep;
            c.history = history;
            if (plan.commit_interval) c.commit_interval = *plan.commit_interval;
            c.size_distribution = plan.size_distribution;
            c.moduli = plan.moduli && mu == 0.0;
            std::string why;
            if (!c.is_valid(&why)) throw InputError(why);
            if (c.size_distribution != "default") start_diameters(c);  // fit the box, match N
            if (seed < 1) throw InputError("seeds must be >= 1");
            keys.push_back({scene, mu, prep, history, seed});
          }
  std::stable_sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return std::make_tuple(a.seed, -a.scene.dim, -a.scene.n, -a.mu) <
           std::make_tuple(b.seed, -b.scene.dim, -b.scene.n, -b.mu);
  });
  std::vector<Task> tasks;
  for (const auto& k : keys) {
    Task t;
    t.name = fmt::format("{}-mu{:g}-{}-{}-seed{}", to_string(k.scene), k.mu, k.prep,
                         history_label(k.history), k.seed);
    t.folder = out / t.name;
    t.args = {"decompress", "--dim", std::to_string(k.scene.dim), "--n", std::to_string(k.scene.n),
              "--mu", fmt::format("{:g}", k.mu), "--seed", std::to_string(k.seed), "--prep", k.prep,
              "--history", k.history, "--out", t.folder.string(), "--continue"};
    if (plan.commit_interval && k.mu > 0.0)
      t.args.insert(t.args.end(), {"--commit-interval", std::to_string(*plan.commit_interval)});
    if (plan.moduli && k.mu == 0.0) t.args.emplace_back("--moduli");
    if (plan.size_distribution.rfind("file:", 0) == 0)
      t.args.insert(t.args.end(), {"--diameters", plan.size_distribution.substr(5)});
    else if (plan.size_distribution != "default")
      t.args.insert(t.args.end(), {"--dist", plan.size_distribution});
    t.args.insert(t.args.end(), {"--threads", std::to_string(plan.threads)});
    tasks.push_back(std::move(t));
  }
  std::set<std::string> names;
  for (const auto& t : tasks)
    if (!names.insert(t.name).second)
      throw InputError(fmt::format("the sweep lists the run {} twice", t.name));
  return tasks;
}

bool finished(const Task& task) { return std::filesystem::exists(task.folder / "summary.json"); }

std::string command_line(const std::string& executable, const Task& task) {
  std::string line = shell_quoted(executable);
  for (const auto& a : task.args) {
    line += ' ';
    line += shell_quoted(a);
  }
  return line;
}

}  // namespace loosepack::sweep
