#pragma once
// Kernel-private: the run's energy ledger, generic over powertrains. Per interval the powertrain's
// flows balance: fuel + battery terminal = wheel + sum(losses) + other bus loads; with the battery's
// own loss, fuel + chemical = wheel + losses + battery loss + accessories + OBD for the whole run.
#include <cmath>
#include <hevsim/roles.hpp>
#include <string>
#include <vector>

#include "kernel/export.hpp"
#include "kernel/summary.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

class EnergyLedger {
 public:
  EnergyLedger() = default;
  explicit EnergyLedger(std::vector<std::string> loss_names)
      : names_(std::move(loss_names)), loss_(names_.size(), 0.0) {}
  /// One interval of length h hours. `b` is the battery's step (nullptr without a battery).
  void add(const Flows& f, const BatteryStep* b, double acc_kw, double obd_kw, double h) {
    fuel_ += f.fuel_kw * h;
    wheel_ += f.wheel_kw * h;
    if (f.wheel_kw > 0)
      wheel_pos_ += f.wheel_kw * h;
    else
      regen_wheel_ -= f.wheel_kw * h;
    for (std::size_t i = 0; i < loss_.size(); ++i) loss_[i] += f.loss_kw[i] * h;
    friction_ += f.friction_brake_kw * h;
    miss_ += f.trace_miss_kw * h;
    acc_ += acc_kw * h;
    obd_ += obd_kw * h;
    double through = f.fuel_kw + std::fabs(f.wheel_kw);
    if (b) {
      chem_ += (b->power_kw + b->loss_kw) * h;
      bloss_ += b->loss_kw * h;
      if (b->power_kw > 0)
        out_ += b->power_kw * h;
      else
        in_ -= b->power_kw * h;
      // Why sign: unmet > 0 is load the battery could not serve.
      unmet_ += b->unmet_kw * h;
      if (b->unmet_kw > 1e-9) ++unmet_steps_;
      through += std::fabs(b->power_kw + b->loss_kw);
    }
    throughput_ += through * h;
  }
  /// Every sum finite (a NaN or infinity in any recorded field shows here).
  bool finite() const;
  double fuel_kwh() const { return fuel_; }
  double wheel_kwh() const { return wheel_; }
  /// summary.energy (the battery terms only `with_battery`).
  EnergyTotals totals(bool with_battery) const;

 private:
  std::vector<std::string> names_;
  std::vector<double> loss_;
  double fuel_ = 0, wheel_ = 0, wheel_pos_ = 0, regen_wheel_ = 0, friction_ = 0, miss_ = 0, acc_ = 0, obd_ = 0;
  double chem_ = 0, bloss_ = 0, out_ = 0, in_ = 0, unmet_ = 0, throughput_ = 0;
  std::size_t unmet_steps_ = 0;
};

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
