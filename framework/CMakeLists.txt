# The framework's layers, one folder each (docs/architecture.md):
#  - sdk/:       what plugins link and see (include/hevsim/: values, parameters, diagnostics, JSON,
#                tables, roles, the registration macro); libhevsim_sdk.so, exported as hevsim::sdk;
#  - kernel/:    the kernel (YAML reader, registry, scenario, runner, session, schema, outputs);
#                libhevsim_kernel.so, linked by the CLI, the batch libraries, the tests and the
#                Python module; never by plugins, not exported;
#  - matrix/:    scenario matrices (a batch library on the kernel's public run API);
#  - calibrate/: fitting a model to test logs (a batch library on the same API);
#  - study/:     gap attribution between runs and strategy tuning (on the same API);
#  - sdp/:       training policies by stochastic dynamic programming (on the same API).
add_subdirectory(sdk)
add_subdirectory(kernel)
# Why the matrix library under HEVSIM_FUZZ too: it holds the results-file reader fuzz_results_json tests.
add_subdirectory(matrix)
if(NOT HEVSIM_FUZZ)
  add_subdirectory(calibrate)
  add_subdirectory(study)
  add_subdirectory(sdp)
endif()
