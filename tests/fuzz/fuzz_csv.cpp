// libFuzzer targets for the CSV readers: FUZZ_GRID selects read_grid_csv (maps), otherwise
// read_csv_table (cycles). The input is written to a file because the readers take paths.
// ConfigError is the expected outcome for bad input; anything else is a finding.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <hevsim/table.hpp>
#include <string>

using namespace hevsim;

namespace {
std::string scratch_file() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/hevsim_fuzz_" + std::to_string(getpid()) + ".csv";
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string file = scratch_file();
  if (std::FILE* f = std::fopen(file.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
#ifdef FUZZ_GRID
    const Grid2D g = read_grid_csv(file, Mark{file, 0, 0}, "file");
    // The reader's promises: >= 2 rows, >= 2 columns, strictly increasing axes, finite values.
    if (g.rows.size() < 2 || g.cols.size() < 2 || g.values.size() != g.rows.size() * g.cols.size()) std::abort();
    if (!strictly_increasing(g.rows) || !strictly_increasing(g.cols)) std::abort();
    for (double v : g.values)
      if (!std::isfinite(v)) std::abort();
    (void)interp1(g.rows, g.rows, 0.5 * (g.rows.front() + g.rows.back()));
#else
    const CsvTable t = read_csv_table(file, Mark{file, 0, 0}, "file");
    if (t.rows() == 0 || t.columns.size() != t.header.size()) std::abort();
    for (const auto& c : t.columns) {
      if (c.size() != t.rows()) std::abort();
      for (double v : c)
        if (!std::isfinite(v)) std::abort();
    }
#endif
  } catch (const ConfigError&) {
  }
  return 0;
}
