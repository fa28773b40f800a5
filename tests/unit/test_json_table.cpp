// The JSON writer (SDK) and reader (matrix::parse_json), and the CSV readers plugins use.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <hevsim/json.hpp>
#include <hevsim/table.hpp>

#include "matrix/matrix.hpp"

using namespace hevsim;

TEST_CASE("JSON round-trips numbers exactly and keeps member order", "[json]") {
  Json j = Json::object();
  j["b"] = 0.1 + 0.2;
  j["a"] = 2800.0;
  j["s"] = "x\"y";
  j["n"]["deep"] = true;
  const Json r = matrix::parse_json(j.dump(), "t.json");
  CHECK(r.members()[0].first == "b");
  CHECK(r.find("b")->number() == 0.1 + 0.2);
  CHECK(j.dump(0) == "{\"b\":0.30000000000000004,\"a\":2800,\"s\":\"x\\\"y\",\"n\":{\"deep\":true}}");
  CHECK(r.find_path("n.deep")->boolean());
  CHECK_THROWS_WITH(matrix::parse_json("{\"a\": }", "t.json"), Catch::StartsWith("t.json: not valid JSON"));
}

TEST_CASE("CSV reader points at the bad cell", "[table]") {
  const auto dir = std::filesystem::path(HEVSIM_BINARY_DIR) / "tests";
  std::filesystem::create_directories(dir);
  const std::string f = (dir / "t.csv").string();
  std::ofstream(f) << "time_s,speed_mps\n0,0\n1,nan\n2\n";
  try {
    read_csv_table(f, Mark{"s.yaml", 3, 9}, "cycle.file");
    FAIL("no error");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 2);
    CHECK(e.diagnostics()[0].str() == f + ":3:3: error: cycle.file: column 2: not a finite number (got 'nan')");
    CHECK(e.diagnostics()[1].str() == f + ":4:1: error: cycle.file: row has 1 cells, header has 2");
  }
  try {
    read_csv_table((dir / "missing.csv").string(), Mark{"s.yaml", 3, 9}, "cycle.file");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.diagnostics()[0].str().rfind("s.yaml:3:9: error: cycle.file: cannot open file", 0) == 0);
  }
}

TEST_CASE("grid reader rejects non-monotonic axes", "[table]") {
  const auto dir = std::filesystem::path(HEVSIM_BINARY_DIR) / "tests";
  const std::string f = (dir / "g.csv").string();
  std::ofstream(f) << "speed_rpm\\torque_Nm,0,10,5\n0,0.5,0.6,0.7\n100,0.5,0.6,0.7\n";
  CHECK_THROWS_WITH(read_grid_csv(f, {}, "map.file"),
                    Catch::Contains("column axis 'torque_Nm' is not strictly increasing"));
  std::ofstream(f) << "speed_rpm\\torque_Nm,0,10\n0,0.5,0.6\n100,0.5,0.6\n\n";
  const Grid2D g = read_grid_csv(f, {}, "map.file");
  CHECK(g.row_axis == "speed_rpm");
  CHECK(g.at(1, 1) == 0.6);
  CHECK(interp1({0, 10}, {0, 1}, 2.5) == 0.25);
  CHECK(interp1({0, 10}, {0, 1}, 20) == 1.0);
}

TEST_CASE("AxisIndex finds the same interval as find_interval, uniform or not", "[table]") {
  const std::vector<double> uniform{0, 0.1, 0.2, 0.30000000000000004, 0.4, 0.5};
  const std::vector<double> ragged{0, 1, 3, 7, 15};
  for (const auto* ax : {&uniform, &ragged}) {
    const AxisIndex idx(*ax);
    for (double q = -1.0; q < 17.0; q += 0.013) CHECK(idx.find(q) == find_interval(*ax, q));
    for (double node : *ax) CHECK(idx.find(node) == find_interval(*ax, node));
  }
}
