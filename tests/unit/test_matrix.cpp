// Scenario matrices: expansion (cartesian, zip, exclude, explicit cases), stable readable ids,
// matrix-file diagnostics, tolerances.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "kernel/registry.hpp"
#include "matrix/matrix.hpp"

using namespace hevsim;
using namespace hevsim::kernel;
using namespace hevsim::matrix;
namespace fs = std::filesystem;

namespace {
// Why per process: ctest runs each test case as its own process, several at once.
struct TmpDir {
  fs::path p = fs::path(HEVSIM_BINARY_DIR) / "tests" / ("tmp_matrix_" + std::to_string(::getpid()));
  ~TmpDir() {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
};
std::string dir() {
  static TmpDir tmp;
  static const std::string d = [] {
    const fs::path& p = tmp.p;
    fs::remove_all(p);
    fs::create_directories(p);
    std::ofstream(p / "base.yaml") << "hevsim: 1\ncycle: {type: cycle.standard, name: udds}\n"
                                      "vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n";
    std::ofstream(p / "other.yaml") << "hevsim: 1\ncycle: {type: cycle.standard, name: hwfet}\n"
                                       "vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n";
    return p.string();
  }();
  return d;
}
Matrix load(const std::string& name, const std::string& body) {
  const std::string f = dir() + "/" + name;
  std::ofstream(f) << "hevsim_matrix: 1\nbase: base.yaml\n" << body;
  return load_matrix(f);
}
std::vector<std::string> ids(const Matrix& m) {
  std::vector<std::string> v;
  for (const auto& c : m.cases) v.push_back(c.id);
  return v;
}
std::string diag_text(const std::string& name, const std::string& body) {
  try {
    load(name, body);
  } catch (const ConfigError& e) {
    std::string s;
    for (const auto& d : e.diagnostics()) s += d.str() + "\n";
    return s;
  }
  return "";
}
}  // namespace

TEST_CASE("matrix: cartesian product, ids from the overrides, sorted", "[matrix]") {
  const Matrix m = load("cart.yaml", "axes:\n  vehicle.mass_kg: [2100, 2800]\n  cycle.name: [udds, hwfet, us06]\n");
  REQUIRE(m.cases.size() == 6);
  CHECK(ids(m) == std::vector<std::string>{"mass_kg-2100__name-hwfet", "mass_kg-2100__name-udds",
                                           "mass_kg-2100__name-us06", "mass_kg-2800__name-hwfet",
                                           "mass_kg-2800__name-udds", "mass_kg-2800__name-us06"});
  const MatrixCase& c = m.cases[0];
  REQUIRE(c.overrides.size() == 2);
  CHECK(c.overrides[0].key == "vehicle.mass_kg");
  CHECK(c.overrides[0].text == "2100");
  CHECK(c.overrides[0].value.mark().line == 4);
  CHECK(c.overrides[1].key == "cycle.name");
  CHECK(c.overrides[1].text == "hwfet");
  CHECK(c.base == fs::path(dir() + "/base.yaml").lexically_normal().string());
}

TEST_CASE("matrix: adding an axis value keeps every existing id", "[matrix]") {
  const Matrix a = load("grow_a.yaml", "axes:\n  vehicle.mass_kg: [2100, 2800]\n  cycle.name: [udds]\n");
  const Matrix b = load("grow_b.yaml", "axes:\n  vehicle.mass_kg: [2100, 2800, 3000]\n  cycle.name: [udds, us06]\n");
  CHECK(a.cases.size() == 2);
  CHECK(b.cases.size() == 6);
  const auto bi = ids(b);
  for (const auto& id : ids(a)) CHECK(std::count(bi.begin(), bi.end(), id) == 1);
}

TEST_CASE("matrix: colliding short names use the full key; bases are named by file stem", "[matrix]") {
  const Matrix m = load(
      "collide.yaml",
      "axes:\n  base: [base.yaml, other.yaml]\n  vehicle.type: [vehicle.road_load]\n  cycle.type: [cycle.standard]\n");
  REQUIRE(m.cases.size() == 2);
  CHECK(ids(m)[0] == "base-base__vehicle.type-vehicle.road_load__cycle.type-cycle.standard");
  CHECK(ids(m)[1] == "base-other__vehicle.type-vehicle.road_load__cycle.type-cycle.standard");
  CHECK(m.cases[1].base == fs::path(dir() + "/other.yaml").lexically_normal().string());
}

TEST_CASE("matrix: flow-map values make sanitized slugs and read back as flow YAML", "[matrix]") {
  const Matrix m = load(
      "flow.yaml", "axes:\n  cycle: [{type: cycle.standard, name: us06}, {type: cycle.csv, file: \"my trace.csv\"}]\n");
  REQUIRE(m.cases.size() == 2);
  CHECK(ids(m) ==
        std::vector<std::string>{"cycle-type_cycle.csv_file_my_trace.csv", "cycle-type_cycle.standard_name_us06"});
  CHECK(m.cases[0].overrides[0].text == "{type: cycle.csv, file: \"my trace.csv\"}");
  CHECK(slug(std::string(80, 'x')).size() == 48);
  CHECK(slug(std::string(80, 'x')) != slug(std::string(81, 'x')));
  CHECK(slug("../a b/c") == "a_b_c");
}

TEST_CASE("matrix: zip groups vary together; exclude drops matching cases", "[matrix]") {
  const Matrix z = load(
      "zip.yaml",
      "axes:\n  vehicle.mass_kg: [2100, 2800, 3000]\n  vehicle.crr: [0.008, 0.009, 0.010]\n  cycle.name: [udds, us06]\n"
      "zip:\n  - [vehicle.mass_kg, vehicle.crr]\n");
  REQUIRE(z.cases.size() == 6);
  for (const auto& c : z.cases) {
    const std::string m = c.overrides[0].text, r = c.overrides[1].text;
    CHECK(((m == "2100" && r == "0.008") || (m == "2800" && r == "0.009") || (m == "3000" && r == "0.010")));
  }
  const Matrix e = load("excl.yaml",
                        "axes:\n  vehicle.mass_kg: [2100, 2800]\n  cycle.name: [udds, us06, hwfet]\n"
                        "exclude:\n  - {vehicle.mass_kg: 2100, cycle.name: us06}\n  - {cycle.name: hwfet}\n");
  CHECK(ids(e) ==
        std::vector<std::string>{"mass_kg-2100__name-udds", "mass_kg-2800__name-udds", "mass_kg-2800__name-us06"});
}

TEST_CASE("matrix: explicit cases, with and without an id, after the product", "[matrix]") {
  const Matrix m = load("cases.yaml",
                        "axes:\n  vehicle.mass_kg: [2100]\n"
                        "cases:\n  - {id: heavy, vehicle.mass_kg: 4000}\n  - {cycle.name: us06, vehicle.crr: 0.01}\n");
  CHECK(ids(m) == std::vector<std::string>{"heavy", "mass_kg-2100", "name-us06__crr-0.01"});
  const Matrix only = load("only_cases.yaml", "cases:\n  - {}\n");
  CHECK(ids(only) == std::vector<std::string>{"base"});
}

TEST_CASE("matrix: format errors point at the matrix file", "[matrix]") {
  CHECK_THAT(
      diag_text(
          "e1.yaml",
          "axes:\n  vehicle.mass_kg: [2100]\n  cycle.name: [udds, us06]\nzip:\n  - [vehicle.mass_kg, cycle.name]\n"),
      Catch::Contains("e1.yaml:7:23: error: zip.0: zipped axes need equal lengths"));
  CHECK_THAT(diag_text("e2.yaml", "axes:\n  vehicle.mass_kg: [2100]\nexclude:\n  - {vehicle.mas_kg: 2100}\n"),
             Catch::Contains("e2.yaml:6:6: error: exclude.0.vehicle.mas_kg: 'vehicle.mas_kg' is not an axis (did you "
                             "mean 'vehicle.mass_kg'?)"));
  CHECK_THAT(diag_text("e3.yaml", "axes:\n  vehicle.mass_kg: [2100, 2100]\n"),
             Catch::Contains("e3.yaml:4:27: error: axes.vehicle.mass_kg: value listed twice"));
  CHECK_THAT(diag_text("e4.yaml", "cases:\n  - {vehicle.mass_kg: 1}\n  - {vehicle.mass_kg: 1}\n"),
             Catch::Contains("also the id of the case at"));
  CHECK_THAT(
      diag_text(
          "e5.yaml",
          "axes: {vehicle.mass_kg: [1]}\nmetrics: [cycle.distance_km]\ntolerances: {cycle.distanc_km: {abs: 1}}\n"),
      Catch::Contains("did you mean 'cycle.distance_km'"));
  CHECK_THAT(diag_text("e6.yaml", "axes: {vehicle.mass_kg: [1]}\nexclude:\n  - {vehicle.mass_kg: 1}\n"),
             Catch::Contains("has no cases"));
}

TEST_CASE("matrix: case validation marks the override in the matrix file", "[matrix]") {
  const Matrix m = load("val.yaml", "axes:\n  vehicle.mass_kg: [2100, -1]\n");
  Session session;  // the built-in plugins of this build (bin/../lib/hevsim/plugins)
  Diagnostics ok, bad;
  resolve_case(m.cases[0], session, {}, ok);  // mass_kg--1 sorts first
  resolve_case(m.cases[1], session, {}, bad);
  REQUIRE(ok.size() == 1);
  CHECK(ok.list()[0].mark.file.find("val.yaml") != std::string::npos);
  CHECK(ok.list()[0].mark.line == 4);
  CHECK(ok.list()[0].path == "vehicle.mass_kg");
  CHECK(bad.empty());
}

TEST_CASE("matrix: tolerance is the larger of abs and rel", "[matrix]") {
  CHECK(within(100.05, 100, Tolerance{0.1, 0}));
  CHECK_FALSE(within(100.2, 100, Tolerance{0.1, 0}));
  CHECK(within(100.2, 100, Tolerance{0.1, 0.01}));
  CHECK_FALSE(within(102, 100, Tolerance{0.1, 0.01}));
  CHECK(within(5, 5, Tolerance{0, 0}));
}
