#pragma once
// Kernel-private: the plugins of one scenario (the plant), built from a resolved scenario through
// the one role list (kKernelRoles).
#include <array>
#include <hevsim/plugin.hpp>
#include <string>
#include <vector>

#include "kernel/export.hpp"
#include "kernel/registry.hpp"
#include "kernel/scenario.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

constexpr std::size_t kRoleCount = static_cast<std::size_t>(RoleId::count);

/// Every plugin of one scenario, each owned with its library, by kernel role.
struct Plant {
  struct Part {
    Owned<PluginBase> object;
    std::string type;
  };
  SimulationParams sim;
  OutputParams output;
  /// The run's fuel: `fuel:` where given, else the powertrain's engine (0: unknown).
  double fuel_lhv_mj_per_kg = 0, fuel_density_kg_per_l = 0;
  std::array<std::vector<Part>, kRoleCount> parts;
  /// The digests of the sections the plant's behaviour depends on (kernel/digest.hpp), handed to
  /// the plugins in Plan::digests.
  std::vector<std::pair<std::string, std::string>> digests;

  const std::vector<Part>& of(RoleId id) const { return parts[static_cast<std::size_t>(id)]; }
  template <class R>
  R* one(RoleId id) const {
    const auto& v = of(id);
    return v.empty() ? nullptr : static_cast<R*>(v.front().object.get());
  }
  /// The type name of the (first) plugin of a role, "" when absent.
  const std::string& type(RoleId id) const;
  /// The plant's part of a Plan: the time step, the powertrain with its type and control space,
  /// the battery, the OBD scheduler, the sections' digests and the fuel. The caller adds the trip.
  Plan plan() const;

  Cycle* cycle() const { return one<Cycle>(RoleId::cycle); }
  Vehicle* vehicle() const { return one<Vehicle>(RoleId::vehicle); }
  Powertrain* powertrain() const { return one<Powertrain>(RoleId::powertrain); }
  Battery* battery() const { return one<Battery>(RoleId::battery); }
  Strategy* strategy() const { return one<Strategy>(RoleId::strategy); }
  ObdScheduler* obd() const { return one<ObdScheduler>(RoleId::obd); }
  Procedure* procedure() const { return one<Procedure>(RoleId::procedure); }
};

/// Creates every plugin of a resolved scenario; all creation errors are collected (ConfigError),
/// plugin failures throw PluginError. `threads`: what Context::threads() tells the plugins
/// (0: run_threads()).
Plant build_plant(const Value& resolved, const Registry& reg, unsigned threads = 0);

/// Builds the plugins of one role of a resolved scenario again, in place of the plant's (the rest
/// of the plant is kept): for hosts that change one section between runs (tuning a strategy).
/// Throws ConfigError and PluginError as build_plant does; on a throw the plant is unchanged.
void rebuild_role(Plant& p, const Value& resolved, RoleId role, const Registry& reg, unsigned threads = 0);

/// The threads one run may use: HEVSIM_THREADS when set (a whole number 1 .. 1024; anything else
/// throws std::invalid_argument naming the value), else every core (1 when unknown).
unsigned run_threads();
/// Whether HEVSIM_THREADS is set (then a matrix does not divide the cores itself).
bool threads_from_environment();

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
