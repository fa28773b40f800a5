// The time-series writer (kernel/recording.hpp): which rows a thinned series keeps, how numbers
// are written, and that the background thread writes the same bytes as the run's own thread.
// Expectations are written out by hand here or checked by parsing the text back.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernel/recording.hpp"

using hevsim::kernel::CsvWriter;

namespace {

/// Writes `n` rows of two columns (k, k / 4) with `step` and returns the text.
std::string rows_text(std::size_t n, std::size_t step) {
  std::string out;
  CsvWriter w = CsvWriter::to_string(out, step);
  w.open({"k", "q"}, n);
  for (std::size_t k = 0; k < n; ++k) {
    const double v[2] = {static_cast<double>(k), static_cast<double>(k) / 4.0};
    w.row(k, v);
  }
  w.close();
  return out;
}

std::string cell(double v) {
  char buf[CsvWriter::kNumberChars + 1];
  char* e = CsvWriter::put(buf, v);
  return std::string(buf, e);
}

// FNV-1a 64 as its definition states it (offset basis 14695981039346656037, prime 1099511628211).
std::uint64_t fnv(const std::string& s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

TEST_CASE("CsvWriter keeps every n-th interval and the last, and none keeps the header", "[recording]") {
  CHECK(rows_text(3, 1) == "k,q\n0,0\n1,0.25\n2,0.5\n");
  // 10 intervals every 4: 0, 4, 8 and the last, 9.
  CHECK(rows_text(10, 4) == "k,q\n0,0\n4,1\n8,2\n9,2.25\n");
  // The last interval falls on the step: not written twice.
  CHECK(rows_text(9, 4) == "k,q\n0,0\n4,1\n8,2\n");
  CHECK(rows_text(5, 0) == "k,q\n");
  CHECK(rows_text(0, 1) == "k,q\n");
}

TEST_CASE("CsvWriter writes each number in its shortest form that reads back exactly, whole numbers plainly",
          "[recording]") {
  CHECK(cell(0.0) == "0");
  CHECK(cell(-0.0) == "0");
  CHECK(cell(3.0) == "3");
  CHECK(cell(-42.0) == "-42");
  CHECK(cell(99999.0) == "99999");
  CHECK(cell(100000.0) == "100000");  // a whole number as an integer, not "1e+05"
  CHECK(cell(120000.0) == "120000");
  CHECK(cell(99999999999999.0) == "99999999999999");
  CHECK(cell(1e15) == "1e+15");  // from 1e15 on, the shortest form
  CHECK(cell(-2.5e20) == "-2.5e+20");
  CHECK(cell(0.1) == "0.1");
  CHECK(cell(2.5) == "2.5");
  CHECK(cell(1e-7) == "1e-07");
  CHECK(cell(345.9879918679122) == "345.9879918679122");
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (int i = 0; i < 20000; ++i) {
    const double v = i % 2 ? u(g) : std::ldexp(u(g), static_cast<int>(g() % 200) - 100);
    const std::string s = cell(v);
    INFO(s);
    CHECK(s.size() <= 24);
    CHECK(std::strtod(s.c_str(), nullptr) == v);
  }
}

TEST_CASE("CsvWriter on its own thread writes the same bytes, and the hash of what it wrote", "[recording]") {
  // Repeated cells (the writer copies the text of a cell equal to the one above), new values,
  // whole numbers and zeros; more rows than two chunks.
  const std::size_t n = 70001, cols = 5;  // enough rows for the thread (it starts above 16384 kept rows)
  std::vector<double> data(n * cols);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-500, 500);
  for (std::size_t k = 0; k < n; ++k) {
    data[k * cols + 0] = static_cast<double>(k);
    data[k * cols + 1] = (k / 100) % 2 ? 27.0 : 0.0;
    data[k * cols + 2] = u(g);
    data[k * cols + 3] = k % 7 == 0 ? u(g) : (k ? data[(k - 1) * cols + 3] : 1.5);
    data[k * cols + 4] = -0.0;
  }
  const std::vector<std::string> names = {"a", "b", "c", "d", "e"};
  for (std::size_t step : {std::size_t{1}, std::size_t{5}}) {
    std::string sync_text;
    CsvWriter s = CsvWriter::to_string(sync_text, step);
    s.open(names, n);
    for (std::size_t k = 0; k < n; ++k) s.row(k, &data[k * cols]);
    s.close();

    const std::filesystem::path file =
        std::filesystem::temp_directory_path() / ("hevsim_test_recording_" + std::to_string(::getpid()) + ".csv");
    std::filesystem::remove(file);
    {
      CsvWriter b = CsvWriter::to_file(file.string(), step);
      b.background(true);
      b.hash_bytes(true);
      b.open(names, n);
      for (std::size_t k = 0; k < n; ++k) b.row(k, &data[k * cols]);
      b.close();
      std::ifstream in(file, std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      CHECK(text.str() == sync_text);
      CHECK(b.bytes() == sync_text.size());
      CHECK(b.fnv1a64() == fnv(sync_text));
      CHECK(b.threaded() == (step == 1));  // 70001 rows go through the thread, 14001 do not
      CHECK(b.rows() == (step == 1 ? n : (n - 1) / 5 + 1 + ((n - 1) % 5 != 0)));
    }
    std::filesystem::remove(file);
  }
}

TEST_CASE("CsvWriter never writes through an existing file, and a failed run's writer stops cleanly", "[recording]") {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("hevsim_test_recording_x_" + std::to_string(::getpid()) + ".csv");
  { std::ofstream(file) << "keep"; }
  CHECK_THROWS_AS(CsvWriter::to_file(file.string(), 1), std::runtime_error);
  std::ifstream in(file);
  std::string s;
  in >> s;
  CHECK(s == "keep");
  std::filesystem::remove(file);
  // Rows queued to the thread and never closed (the run failed): the destructor stops the thread.
  std::string out;
  {
    CsvWriter w = CsvWriter::to_string(out, 1);
    w.background(true);
    w.open({"x"}, 100000);
    for (std::size_t k = 0; k < 9000; ++k) {
      const double v = static_cast<double>(k);
      w.row(k, &v);
    }
  }
  SUCCEED("no hang, no crash");
}
