#include "loosepack/sweep/aggregate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/protocol/jamming_point.hpp"

namespace loosepack::sweep {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();  // getline drops it
  return cells;
}

// An empty cell is a missing value (the density of a histogram's overflow row).
double number(const std::string& text, const fs::path& file) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size())
    throw InputError(fmt::format("{}: '{}' is not a number", file.string(), text));
  return v;
}

// Rows of a CSV with a header, as name -> column of numbers.
std::map<std::string, std::vector<double>> read_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot be read", file.string()));
  std::string line;
  if (!std::getline(in, line)) throw InputError(fmt::format("{}: empty", file.string()));
  const auto header = split(line);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != header.size())
      throw InputError(fmt::format("{}: a row has {} cells, the header {}", file.string(), cells.size(),
                                   header.size()));
    for (std::size_t k = 0; k < cells.size(); ++k) columns[header[k]].push_back(number(cells[k], file));
  }
  return columns;
}

const std::vector<double>& column(const std::map<std::string, std::vector<double>>& csv,
                                  const std::string& name, const fs::path& file) {
  const auto it = csv.find(name);
  if (it == csv.end()) throw InputError(fmt::format("{}: no column '{}'", file.string(), name));
  return it->second;
}

// The run's fit window (fit_pressure_max of its run.json; the protocol's default without one).
double fit_window(const fs::path& folder) {
  const fs::path path = folder / "run.json";
  double window = DecompressionConfig{}.fit_pressure_max;
  if (!fs::exists(path)) return window;
  std::ifstream in(path);
  try {
    return nlohmann::json::parse(in).value("fit_pressure_max", window);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed run settings: {}", path.string(), e.what()));
  }
}

RunRecord read_run(const fs::path& folder) {
  RunRecord r;
  r.folder = folder;
  const fs::path summary_path = folder / "summary.json";
  std::ifstream in(summary_path);
  try {
    const auto s = nlohmann::json::parse(in);
    s.at("dim").get_to(r.dim);
    s.at("n").get_to(r.n);
    s.at("mu").get_to(r.mu);
    s.at("seed").get_to(r.seed);
    s.at("prep").get_to(r.prep);
    s.at("history").get_to(r.history);
    r.size_distribution = s.value("size_distribution", r.size_distribution);
    s.at("phi_c").get_to(r.phi_c);
    s.at("z_c").get_to(r.z_c);
    s.at("converged").get_to(r.converged);
    s.at("last_jammed").at("sliding_fraction").get_to(r.sliding_fraction);
    s.at("last_jammed").at("phi").get_to(r.phi_last);
    s.at("last_jammed").at("pressure").get_to(r.pressure_last);
    s.at("last_jammed").at("z").get_to(r.z_last);
    r.mean_zeta = s.at("last_jammed").value("mean_zeta", 0.0);
    r.isostatic = s.contains("rigidity") && s["rigidity"].value("verdict", "") == "isostatic";
    if (s.contains("rigidity") && s["rigidity"].contains("local_floppy_modes"))
      r.only_local_floppy = s["rigidity"].at("floppy_modes").get<long>() ==
                            s["rigidity"].at("local_floppy_modes").get<long>();
    const double fit_pressure = s.contains("fit") ? s["fit"].value("pressure_max", 0.0) : 0.0;
    r.fit_in_window = fit_pressure > 0.0 && fit_pressure <= fit_window(folder);
    r.force_evaluations = s.value("force_evaluations", 0L);
    r.wall_seconds = s.value("wall_seconds", 0.0);
    if (s.contains("loosepack") && s["loosepack"].is_object())
      r.commit = s["loosepack"].value("commit", std::string("unknown"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed summary: {}", summary_path.string(), e.what()));
  }
  const fs::path trace_path = folder / "trace.csv";
  const auto trace = read_csv(trace_path);
  const auto& phi = column(trace, "phi", trace_path);
  const auto& p = column(trace, "pressure", trace_path);
  const auto& z = column(trace, "z", trace_path);
  for (std::size_t k = 0; k < phi.size(); ++k) r.trace.push_back({phi[k], p[k], z[k]});
  const fs::path moduli_path = folder / "moduli.csv";
  if (fs::exists(moduli_path)) {
    r.has_moduli = true;
    const auto moduli = read_csv(moduli_path);
    const auto& step = column(moduli, "step", moduli_path);
    const auto& m_phi = column(moduli, "phi", moduli_path);
    const auto& m_p = column(moduli, "pressure", moduli_path);
    const auto& m_z = column(moduli, "z", moduli_path);
    const auto& bulk = column(moduli, "bulk_modulus", moduli_path);
    const auto& shear = column(moduli, "shear_modulus", moduli_path);
    for (std::size_t k = 0; k < step.size(); ++k)
      r.moduli.push_back({static_cast<int>(std::lround(step[k])), m_phi[k], m_p[k], m_z[k], bulk[k], shear[k]});
  }
  for (const std::string name : {"force_fn", "force_ft", "zeta"}) {
    const fs::path file = folder / (name + ".csv");
    if (!fs::exists(file)) continue;
    const auto h = read_csv(file);
    const auto& lo = column(h, "bin_low", file);
    const auto& hi = column(h, "bin_high", file);
    const auto& count = column(h, "count", file);
    auto& bins = r.histograms[name];
    for (std::size_t k = 0; k < lo.size(); ++k) bins.push_back({lo[k], hi[k], std::lround(count[k])});
  }
  return r;
}

std::string fixed(double v, int digits) { return fmt::format("{:.{}f}", v, digits); }

// "mean ± sem", or "mean (1 run)" where there is no spread to give.
std::string plus_minus(const MeanSem& m, int digits) {
  return std::isnan(m.sem) ? fmt::format("{} (1 run)", fixed(m.mean, digits))
                           : fmt::format("{} ± {}", fixed(m.mean, digits), fixed(m.sem, digits));
}

// The exponent cell of a power law: none below 2 points, no error at exactly 2.
std::string exponent_text(const PowerLaw& l) {
  if (l.points < 2) return "-";
  if (std::isnan(l.exponent_err)) return fixed(l.exponent, 3) + " (no error from 2 points)";
  return fixed(l.exponent, 3) + " ± " + fixed(l.exponent_err, 3);
}

}  // namespace

std::vector<RunRecord> read_runs(const std::vector<fs::path>& roots, int* unfinished) {
  std::set<fs::path> folders, open;
  for (const auto& root : roots) {
    if (!fs::is_directory(root)) throw InputError(fmt::format("{}: not a folder", root.string()));
    const auto consider = [&](const fs::path& f) {
      if (fs::exists(f / "summary.json")) folders.insert(fs::weakly_canonical(f));
      else if (fs::exists(f / "checkpoint.json") || fs::exists(f / "run.json")) open.insert(f);
    };
    consider(root);
    for (const auto& entry : fs::directory_iterator(root))
      if (entry.is_directory()) consider(entry.path());
  }
  if (unfinished) *unfinished = static_cast<int>(open.size());
  std::vector<RunRecord> runs;
  for (const auto& f : folders) runs.push_back(read_run(f));
  // Settings are told apart by scene, mu, prep and history: runs of another size
  // distribution in the same scene would be averaged with them.
  std::map<std::pair<int, int>, const RunRecord*> first_of_scene;
  for (const auto& r : runs) {
    const auto [it, inserted] = first_of_scene.try_emplace({r.dim, r.n}, &r);
    if (!inserted && it->second->size_distribution != r.size_distribution)
      throw InputError(fmt::format("{} (size distribution {}) and {} ({}) are runs of {}D N = {}: "
                                   "aggregate runs of one size distribution at a time",
                                   it->second->folder.string(), it->second->size_distribution,
                                   r.folder.string(), r.size_distribution, r.dim, r.n));
  }
  return runs;
}

MeanSem mean_sem(const std::vector<double>& values) {
  MeanSem m;
  if (values.empty()) return m;
  const double n = static_cast<double>(values.size());
  m.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  m.sem = std::numeric_limits<double>::quiet_NaN();
  if (values.size() > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    m.sem = std::sqrt(ss / (n - 1.0) / n);
  }
  return m;
}

std::vector<GroupStats> group_stats(const std::vector<RunRecord>& runs) {
  std::map<GroupKey, std::vector<const RunRecord*>> groups;
  for (const auto& r : runs) groups[{r.dim, r.n, r.prep, r.history, r.mu}].push_back(&r);
  std::vector<GroupStats> stats;
  for (const auto& [key, members] : groups) {
    GroupStats g;
    g.key = key;
    std::vector<double> phi, z, ns, zeta, phi_last, pressure_last, z_last;
    for (const auto* r : members) {
      ++g.runs;
      g.converged += r->converged ? 1 : 0;
      g.isostatic += r->isostatic ? 1 : 0;
      g.fit_in_window += r->fit_in_window ? 1 : 0;
      if (r->only_local_floppy) {
        ++g.local_floppy_known;
        g.only_local_floppy += *r->only_local_floppy ? 1 : 0;
      }
      phi.push_back(r->phi_c);
      z.push_back(r->z_c);
      ns.push_back(r->sliding_fraction);
      zeta.push_back(r->mean_zeta);
      phi_last.push_back(r->phi_last);
      pressure_last.push_back(r->pressure_last);
      z_last.push_back(r->z_last);
    }
    g.phi_c = mean_sem(phi);
    g.z_c = mean_sem(z);
    g.sliding_fraction = mean_sem(ns);
    g.mean_zeta = mean_sem(zeta);
    g.phi_last = mean_sem(phi_last);
    g.pressure_last = mean_sem(pressure_last);
    g.z_last = mean_sem(z_last);
    stats.push_back(g);
  }
  return stats;
}

namespace {

// y = prefactor x^exponent over the points with x, y > 0, for the series of law (dim, n,
// prep, history set).
void add_law(std::vector<PowerLaw>& laws, PowerLaw law, std::string name, std::string range,
             const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (x[k] > 0.0 && y[k] > 0.0) {
      lx.push_back(std::log(x[k]));
      ly.push_back(std::log(y[k]));
    }
  law.name = std::move(name);
  law.range = std::move(range);
  law.points = static_cast<int>(lx.size());
  if (law.points >= 2) {
    const LineFit f = fit_line(lx, ly);
    law.exponent = f.slope;
    // A line through two points has no residual to estimate its error from.
    law.exponent_err = law.points > 2 ? f.slope_err : std::numeric_limits<double>::quiet_NaN();
    law.prefactor = std::exp(f.at(0.0));
  }
  laws.push_back(law);
}

void add_law(std::vector<PowerLaw>& laws, const GroupStats& ref, std::string name, std::string range,
             const std::vector<double>& x, const std::vector<double>& y) {
  PowerLaw law;
  law.dim = ref.key.dim;
  law.n = ref.key.n;
  law.prep = ref.key.prep;
  law.history = ref.key.history;
  add_law(laws, std::move(law), std::move(name), std::move(range), x, y);
}

// A state with both moduli (B > 0: G/B is defined).
bool moduli_given(const ModuliPoint& m) { return std::isfinite(m.bulk) && std::isfinite(m.shear) && m.bulk > 0.0; }

}  // namespace

std::vector<PowerLaw> power_laws(const std::vector<GroupStats>& groups, const PowerLawRanges& ranges) {
  std::map<std::tuple<int, int, std::string, std::string>, std::vector<const GroupStats*>> series;
  for (const auto& g : groups) series[{g.key.dim, g.key.n, g.key.prep, g.key.history}].push_back(&g);
  std::vector<PowerLaw> laws;
  for (const auto& [key, members] : series) {  // members sorted by mu (map order of GroupKey)
    // A series at one mu (a history sweep at mu = 1 only) has no law in mu.
    if (members.size() < 2) continue;
    const GroupStats* zero = members.front()->key.mu == 0.0 ? members.front() : nullptr;
    const GroupStats* top = members.back();
    if (zero) {
      std::vector<double> mu, dphi, dz;
      for (const auto* g : members)
        if (g->key.mu > 0.0 && g->key.mu <= ranges.small_mu_max) {
          mu.push_back(g->key.mu);
          dphi.push_back(zero->phi_c.mean - g->phi_c.mean);
          dz.push_back(zero->z_c.mean - g->z_c.mean);
        }
      const std::string range = fmt::format("0 < mu <= {:g}", ranges.small_mu_max);
      add_law(laws, *zero, "dphi_c0_vs_mu", range, mu, dphi);
      add_law(laws, *zero, "dz_c0_vs_mu", range, mu, dz);
      add_law(laws, *zero, "dphi_c0_vs_dz_c0", range, dz, dphi);
    }
    if (top->key.mu > ranges.large_mu_min) {
      std::vector<double> dphi, dz;
      for (const auto* g : members)
        if (g->key.mu >= ranges.large_mu_min && g->key.mu < top->key.mu) {
          dphi.push_back(g->phi_c.mean - top->phi_c.mean);
          dz.push_back(g->z_c.mean - top->z_c.mean);
        }
      add_law(laws, *top, "dphi_cinf_vs_dz_cinf",
              fmt::format("{:g} <= mu < {:g} (inf: mu = {:g})", ranges.large_mu_min, top->key.mu, top->key.mu),
              dz, dphi);
    }
  }
  return laws;
}

std::vector<Collapse> collapse(const std::vector<RunRecord>& runs) {
  std::map<std::tuple<int, int, std::string, std::string>, std::array<std::vector<double>, 4>> pooled;
  for (const auto& r : runs) {
    auto& [lx_p, lp, lx_z, ldz] = pooled[{r.dim, r.n, r.prep, r.history}];
    for (const auto& s : r.trace) {
      const double x = s.phi - r.phi_c;
      if (!(x > 0.0)) continue;
      if (s.pressure > 0.0) {
        lx_p.push_back(std::log(x));
        lp.push_back(std::log(s.pressure));
      }
      if (s.z - r.z_c > 0.0) {
        lx_z.push_back(std::log(x));
        ldz.push_back(std::log(s.z - r.z_c));
      }
    }
  }
  std::vector<Collapse> result;
  for (const auto& [key, data] : pooled) {
    Collapse c;
    std::tie(c.dim, c.n, c.prep, c.history) = key;
    c.pressure_points = static_cast<int>(data[0].size());
    c.z_points = static_cast<int>(data[2].size());
    if (c.pressure_points >= 3) {
      const auto f = fit_line(data[0], data[1]);
      c.alpha = f.slope;
      c.alpha_err = f.slope_err;
    }
    if (c.z_points >= 3) {
      const auto f = fit_line(data[2], data[3]);
      c.beta = f.slope;
      c.beta_err = f.slope_err;
    }
    result.push_back(c);
  }
  return result;
}

std::vector<PowerLaw> moduli_laws(const std::vector<RunRecord>& runs) {
  struct Series {
    std::vector<double> dz, ratio;
    int runs = 0;
  };
  std::map<std::tuple<int, int, std::string, std::string>, Series> pooled;
  for (const auto& r : runs) {
    if (r.mu != 0.0 || !r.has_moduli) continue;
    auto& s = pooled[{r.dim, r.n, r.prep, r.history}];
    ++s.runs;
    for (const auto& m : r.moduli)
      if (moduli_given(m)) {
        s.dz.push_back(m.z - r.z_c);
        s.ratio.push_back(m.shear / m.bulk);
      }
  }
  std::vector<PowerLaw> laws;
  for (const auto& [key, s] : pooled) {
    PowerLaw law;
    std::tie(law.dim, law.n, law.prep, law.history) = key;
    add_law(laws, std::move(law), "G_over_B_vs_dz",
            fmt::format("mu = 0, z > z_c, G > 0; {} run{}", s.runs, s.runs == 1 ? "" : "s"), s.dz, s.ratio);
  }
  return laws;
}

ModuliCoverage moduli_coverage(const std::vector<RunRecord>& runs) {
  ModuliCoverage c;
  for (const auto& r : runs)
    if (r.mu == 0.0) ++(r.has_moduli ? c.with : c.without);
  return c;
}

std::string write_aggregate(const std::vector<RunRecord>& runs, const PowerLawRanges& ranges,
                            const fs::path& out) {
  const auto groups = group_stats(runs);
  auto laws = power_laws(groups, ranges);
  const auto elastic = moduli_laws(runs);
  laws.insert(laws.end(), elastic.begin(), elastic.end());
  const ModuliCoverage coverage = moduli_coverage(runs);
  const auto collapses = collapse(runs);

  std::string csv =
      "dim,n,prep,history,mu,runs,converged,isostatic_share,only_local_floppy,local_floppy_known,"
      "fit_in_window,phi_c,phi_c_sem,z_c,z_c_sem,"
      "sliding_fraction,sliding_fraction_sem,mean_zeta,mean_zeta_sem,phi_last,phi_last_sem,"
      "pressure_last,pressure_last_sem,z_last,z_last_sem\n";
  std::string md =
      "| dim | N | prep | history | mu | runs | converged | isostatic | floppy modes all local | "
      "fit in p window | phi_c | z_c | n_s | last jammed phi | its p | its z |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) {
    const auto& k = g.key;
    csv += fmt::format("{},{},{},{},{:g},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", k.dim, k.n, k.prep,
                       k.history, k.mu, g.runs, g.converged, static_cast<double>(g.isostatic) / g.runs,
                       g.only_local_floppy, g.local_floppy_known, g.fit_in_window,
                       g.phi_c.mean, g.phi_c.sem, g.z_c.mean, g.z_c.sem, g.sliding_fraction.mean,
                       g.sliding_fraction.sem, g.mean_zeta.mean, g.mean_zeta.sem, g.phi_last.mean,
                       g.phi_last.sem, g.pressure_last.mean, g.pressure_last.sem, g.z_last.mean,
                       g.z_last.sem);
    md += fmt::format("| {} | {} | {} | {} | {:g} | {} | {} | {}/{} | {}/{} | {}/{} | {} | {} | {} | {} | {:.1e} | {} |\n",
                      k.dim, k.n, k.prep, k.history, k.mu, g.runs, g.converged, g.isostatic, g.runs,
                      g.only_local_floppy, g.local_floppy_known, g.fit_in_window, g.runs, plus_minus(g.phi_c, 4),
                      plus_minus(g.z_c, 3), plus_minus(g.sliding_fraction, 3), plus_minus(g.phi_last, 4),
                      g.pressure_last.mean, plus_minus(g.z_last, 3));
  }
  write_file_atomically(out / "jamming_points.csv", csv);
  write_file_atomically(out / "jamming_points.md", md);

  std::string laws_csv = "dim,n,prep,history,law,exponent,exponent_err,prefactor,points,range\n";
  std::string laws_md = "| dim | N | prep | history | law | exponent | points | range |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& l : laws) {
    laws_csv += fmt::format("{},{},{},{},{},{},{},{},{},\"{}\"\n", l.dim, l.n, l.prep, l.history, l.name,
                            l.exponent, l.exponent_err, l.prefactor, l.points, l.range);
    laws_md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", l.dim, l.n, l.prep, l.history,
                           l.name, exponent_text(l), l.points, l.range);
  }
  write_file_atomically(out / "power_laws.csv", laws_csv);

  std::string collapse_csv = "dim,n,prep,history,alpha,alpha_err,pressure_points,beta,beta_err,z_points\n";
  std::string collapse_md = "| dim | N | prep | history | p ~ dphi^alpha | z - z_c ~ dphi^beta |\n|---|---|---|---|---|---|\n";
  for (const auto& c : collapses) {
    collapse_csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", c.dim, c.n, c.prep, c.history, c.alpha,
                                c.alpha_err, c.pressure_points, c.beta, c.beta_err, c.z_points);
    collapse_md += fmt::format("| {} | {} | {} | {} | {} ± {} ({} states) | {} ± {} ({} states) |\n", c.dim,
                               c.n, c.prep, c.history, fixed(c.alpha, 3), fixed(c.alpha_err, 3),
                               c.pressure_points, fixed(c.beta, 3), fixed(c.beta_err, 3), c.z_points);
  }
  write_file_atomically(out / "collapse.csv", collapse_csv);

  // Per-state data for the figures: the trace of every run, and the pooled histograms.
  std::string states = "dim,n,prep,history,mu,seed,phi,pressure,z,phi_c,z_c\n";
  for (const auto& r : runs)
    for (const auto& s : r.trace)
      states += fmt::format("{},{},{},{},{:g},{},{},{},{},{},{}\n", r.dim, r.n, r.prep, r.history, r.mu, r.seed,
                            s.phi, s.pressure, s.z, r.phi_c, r.z_c);
  write_file_atomically(out / "states.csv", states);

  // The states of the G/B laws: every state with moduli of the frictionless runs that have them.
  if (coverage.with > 0) {
    std::string moduli = "dim,n,prep,history,mu,seed,step,phi,pressure,z,z_c,bulk_modulus,shear_modulus,shear_over_bulk\n";
    for (const auto& r : runs)
      if (r.mu == 0.0 && r.has_moduli)
        for (const auto& m : r.moduli)
          if (moduli_given(m))
            moduli += fmt::format("{},{},{},{},{:g},{},{},{},{},{},{},{},{},{}\n", r.dim, r.n, r.prep, r.history,
                                  r.mu, r.seed, m.step, m.phi, m.pressure, m.z, r.z_c, m.bulk, m.shear,
                                  m.shear / m.bulk);
    write_file_atomically(out / "moduli.csv", moduli);
  }

  std::map<std::tuple<GroupKey, std::string>, std::map<double, Bin>> pooled;
  for (const auto& r : runs)
    for (const auto& [name, bins] : r.histograms) {
      auto& h = pooled[{GroupKey{r.dim, r.n, r.prep, r.history, r.mu}, name}];
      for (const auto& b : bins) {
        auto& slot = h[b.low];
        slot.low = b.low;
        slot.high = b.high;
        slot.count += b.count;
      }
    }
  std::string dist = "dim,n,prep,history,mu,quantity,bin_low,bin_high,count,density\n";
  for (const auto& [key, bins] : pooled) {
    const auto& [g, name] = key;
    long total = 0;
    for (const auto& [low, b] : bins) total += b.count;
    for (const auto& [low, b] : bins)
      dist += fmt::format("{},{},{},{},{:g},{},{},{},{},{}\n", g.dim, g.n, g.prep, g.history, g.mu, name, b.low,
                          b.high, b.count, total > 0 ? b.count / (total * (b.high - b.low)) : 0.0);
  }
  write_file_atomically(out / "distributions.csv", dist);

  // G/B: which frictionless runs carry moduli, when any does.
  const std::string moduli_note =
      coverage.with > 0
          ? fmt::format("G_over_B_vs_dz: G/B against z - z_c over every state of the {} frictionless run{} "
                        "with moduli.csv ({} without, left out), z_c each run's own.\n\n",
                        coverage.with, coverage.with == 1 ? "" : "s", coverage.without)
          : "";
  write_file_atomically(out / "report.md",
                        fmt::format("## Jamming points (mean ± standard error over seeds)\n\n{}\n"
                                    "## Power laws (least squares on logarithms; error: standard error of the slope)\n\n{}\n{}"
                                    "## Scaling collapse above jamming (all mu and seeds pooled; "
                                    "dphi = phi - phi_c of each run)\n\n{}",
                                    md, laws_md, moduli_note, collapse_md));
  return md;
}

}  // namespace loosepack::sweep
