#pragma once
// Test helpers for procedures: scenarios written to a temporary folder, run through the session
// into a run folder, and each run's timeseries CSV read back for hand calculations.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "kernel/session.hpp"
#include "plugin_fixture.hpp"

namespace hevsim::test {

namespace fs = std::filesystem;

/// A temporary folder for the test's scenarios and run folders, removed at the end.
struct TempDir {
  fs::path dir;
  explicit TempDir(const std::string& tag) {
    dir = fs::temp_directory_path() / ("hevsim_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

/// One CSV file: columns by name.
struct Csv {
  std::map<std::string, std::vector<double>> col;
  std::size_t rows = 0;
  const std::vector<double>& at(const std::string& name) const {
    auto it = col.find(name);
    REQUIRE(it != col.end());
    return it->second;
  }
};

inline Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  Csv c;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string v; std::getline(ls, v, ',') && i < names.size(); ++i) c.col[names[i]].push_back(std::stod(v));
    ++c.rows;
  }
  return c;
}

/// A scenario file run as `hevsim run FILE --out DIR` does; returns the summary.
inline Json run_to_folder(const std::string& file, const std::string& out) {
  kernel::Session s;
  kernel::ScenarioInput in;
  in.file = file;
  kernel::Prepared p = s.prepare(in, {});
  kernel::RunFolder folder(out, false);
  kernel::RunOutputs o;
  o.folder = &folder;
  const kernel::RunResult r = s.run(p, o);
  folder.commit();
  return r.json();
}

/// Sums over a run's rows (dt = 1 s): distance m, energies kWh.
struct RunSums {
  double m = 0, fuel = 0, chem = 0, gen_with_fuel = 0, fuel_with_gen = 0, tractive = 0;
  double first_soc = 0, last_soc = 0;
};
inline RunSums sums(const Csv& c) {
  RunSums s;
  const auto &v = c.at("speed_mps"), &f = c.at("fuel_kw"), &w = c.at("wheel_power_kw");
  const bool batt = c.col.count("battery_kw") > 0;  // a conventional car has none
  const std::vector<double> zero(c.rows, 0.0);
  const auto &b = batt ? c.at("battery_kw") : zero, &l = batt ? c.at("battery_loss_kw") : zero,
             &soc = batt ? c.at("soc_pct") : zero;
  const std::vector<double>* g = c.col.count("genset_elec_kw") ? &c.at("genset_elec_kw") : nullptr;
  for (std::size_t k = 0; k < c.rows; ++k) {
    s.m += v[k];
    s.fuel += f[k] / 3600.0;
    s.chem += (b[k] + l[k]) / 3600.0;
    s.tractive += std::max(w[k], 0.0) / 3600.0;
    if (g && f[k] > 0) {
      s.gen_with_fuel += (*g)[k];
      s.fuel_with_gen += f[k];
    }
  }
  s.first_soc = soc.front();
  s.last_soc = soc.back();
  return s;
}

inline const Json& at(const Json& j, const std::string& path) {
  const Json* v = j.find_path(path);
  INFO(path);
  REQUIRE(v != nullptr);
  return *v;
}
inline double number(const Json& j, const std::string& path) {
  const Json& v = at(j, path);
  INFO(path);
  REQUIRE(v.kind() == Json::Kind::number);
  return v.number();
}

}  // namespace hevsim::test
