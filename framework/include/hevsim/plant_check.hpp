#pragma once
/// Checks a plugin makes against the rest of the plant before anything runs. A plugin class that
/// also derives from PlantCheck gets check_plant() once every plugin of the scenario is built: by
/// `hevsim validate`, before `hevsim run` and before each matrix case. Example: strategy.dp says
/// which of its controls the gen-set cannot deliver, and refuses a grid too large to solve.
#include <cstddef>
#include <hevsim/roles.hpp>
#include <string>

namespace hevsim {

/// What a plant check sees: the built plugins (nullptr when the scenario has none) and the trip.
struct PlantView {
  const Genset* genset = nullptr;
  const Battery* battery = nullptr;
  const ObdScheduler* obd = nullptr;
  double dt_s = 1;            ///< simulation.time_step_s
  double duration_s = 0;      ///< the cycle's duration
  std::size_t intervals = 0;  ///< time steps of the run
};

/// Where a plant check reports. `key` names a parameter of the plugin's own section ("controls",
/// "controls[2]"); the kernel adds the section path and the scenario location.
class PlantReport {
 public:
  virtual ~PlantReport();
  /// A configuration error: exit 2, nothing runs.
  virtual void error(const std::string& key, const std::string& message) = 0;
  /// Printed before the run and recorded in the summary's `warnings`; the run goes on.
  virtual void warning(const std::string& key, const std::string& message) = 0;
};

/// Mix-in for plugin classes: `class DpStrategy final : public Strategy, public PlantCheck`.
class PlantCheck {
 public:
  virtual ~PlantCheck();
  virtual void check_plant(const PlantView& plant, PlantReport& report) const = 0;
};

}  // namespace hevsim
