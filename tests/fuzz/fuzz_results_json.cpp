// libFuzzer target: the text of a matrix results file -> hevsim::Json, parsed within the results
// limits and validated field by field (matrix::parse_results, what compare and merge read), then
// the baseline and CSV a valid one gives. InputError is an expected outcome; a crash, a sanitizer
// report, a runaway allocation (-rss_limit_mb) or another exception escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <hevsim/diagnostics.hpp>
#include <string>

#include "matrix/matrix.hpp"

using namespace hevsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const Json j = matrix::parse_results(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
    std::vector<std::string> metrics;
    for (const Json& m : j.find("metrics")->elements()) metrics.push_back(m.string());
    (void)matrix::results_csv(metrics, j.find("cases")->elements());
    const Json base = matrix::strip_timing(j);
    (void)matrix::results_csv(metrics, base.find("cases")->elements());
  } catch (const InputError&) {
  }
  return 0;
}
