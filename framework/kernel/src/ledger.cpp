#include "kernel/ledger.hpp"

#include <cmath>

namespace hevsim::kernel {

bool EnergyLedger::finite() const {
  bool ok = std::isfinite(fuel_) && std::isfinite(wheel_) && std::isfinite(friction_) && std::isfinite(miss_) &&
            std::isfinite(chem_) && std::isfinite(bloss_) && std::isfinite(unmet_) && std::isfinite(throughput_) &&
            std::isfinite(obd_) && std::isfinite(acc_);
  for (double l : loss_) ok = ok && std::isfinite(l);
  return ok;
}

EnergyTotals EnergyLedger::totals(bool with_battery) const {
  EnergyTotals e;
  e.battery = with_battery;
  e.fuel_kwh = fuel_;
  e.battery_chemical_net_kwh = chem_;
  e.battery_out_kwh = out_;
  e.battery_in_kwh = in_;
  e.wheel_net_kwh = wheel_;
  e.wheel_propulsion_kwh = wheel_pos_;
  e.regen_wheel_kwh = regen_wheel_;
  e.friction_brake_kwh = friction_;
  e.trace_miss_kwh = miss_;
  double sum = 0;
  for (std::size_t i = 0; i < loss_.size(); ++i) {
    e.losses.emplace_back(names_[i], loss_[i]);
    sum += loss_[i];
  }
  e.battery_loss_kwh = bloss_;
  e.accessory_kwh = acc_;
  e.obd_kwh = obd_;
  e.battery_unmet_kwh = unmet_;
  e.battery_unmet_steps = unmet_steps_;
  // Why no unmet term: a powertrain keeps within the bus's limits; power a battery refused shows here.
  e.balance_residual_kwh = (fuel_ + chem_) - (wheel_ + sum + bloss_ + acc_ + obd_);
  e.throughput_kwh = throughput_;
  return e;
}

}  // namespace hevsim::kernel
