// motor.map: single-speed traction drive, eq. (4): efficiency map over motor speed x torque
// (a nested `map` section) plus a peak-torque curve, behind a fixed gear.
//   n_motor = v / r_wheel * G * 60 / (2 pi)            [rpm]
//   motoring: P_mech = P_wheel / eta_gear, T = P_mech / omega, limited by T_peak(n) and by the
//             electrical power the bus can supply -> shortfall; P_elec = P_mech / eta(n, T)
//   regen:    P_mech = |P_wheel| * eta_gear (into the motor), P_elec = P_mech * eta(n, T < 0),
//             capped by the bus limit and max_regen_power_kw; the rest is friction braking.
// Balance, by construction: elec = wheel + loss + gear_loss;  request = wheel + shortfall - friction.
#include <algorithm>
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <sstream>

namespace {

using hevsim::ConfigError;
using hevsim::Mark;

using hevsim::format_number;

class MapMotor final : public hevsim::Motor {
 public:
  struct Params {
    hevsim::Value efficiency_map;
    std::string torque_limits_file, torque_column, speed_column;
    double speed_scale, torque_scale, gear_ratio, gear_efficiency, wheel_radius_m, max_regen_power_kw;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.section("efficiency_map", &Params::efficiency_map, "map",
              "Motor + inverter efficiency over motor speed [rpm] x shaft torque [N m] (eq. 4). Its own x_scale / "
              "y_scale must match speed_scale / torque_scale; it needs negative torque (mirror_negative_y) for regen.");
    s.path("torque_limits_file", &Params::torque_limits_file,
           "CSV with a speed column [rpm] and a peak-torque column [N m].");
    s.string("speed_column", &Params::speed_column, "Speed column of the torque-limits file [rpm].").def("speed_rpm");
    s.string("torque_column", &Params::torque_column, "Peak (motoring and regenerating) torque column [N m].")
        .def("max_peak_torque_Nm");
    s.number("speed_scale", &Params::speed_scale, "", "Scales the limit curve's speeds (use the map's x_scale too).")
        .def(1.88)
        .gt(0)
        .le(100)
        .reason(
            "UQM PowerPhase 100 data stop at 4400 rpm; a 7.82:1 gear on a 0.326 m wheel needs 8272 rpm at "
            "130 km/h, so 4400 * 1.88 = 8272 rpm.");
    s.number("torque_scale", &Params::torque_scale, "", "Scales the limit curve's torques (use the map's y_scale too).")
        .def(0.524)
        .gt(0)
        .le(100)
        .reason("Keeps the paper's 100 kW peak: the file peaks at 101.5 kW, 101.5 * 1.88 * 0.524 = 100.0 kW.");
    s.number("gear_ratio", &Params::gear_ratio, "", "Single-speed reduction, motor : wheel (the paper: 7.82).")
        .def(7.82)
        .gt(0)
        .le(50);
    s.number("gear_efficiency", &Params::gear_efficiency, "", "Gear efficiency, applied in both directions.")
        .def(0.97)
        .gt(0)
        .le(1)
        .reason("Not in the paper; 0.97 is typical of a single-stage helical reduction with differential.");
    s.number("wheel_radius_m", &Params::wheel_radius_m, "m", "Loaded (rolling) wheel radius.")
        .def(0.326)
        .gt(0)
        .le(2)
        .reason("Not in the paper; a 2013 Malibu 225/50R17 tire is 0.328 m unloaded, about 0.326 m rolling.");
    s.number("max_regen_power_kw", &Params::max_regen_power_kw, "kW",
             "Extra cap on regenerated electrical power (0 = none beyond the bus limit given each step).")
        .def(0.0)
        .ge(0)
        .le(10000)
        .reason("The paper limits regen current only through the bus (gen-set charging), which the kernel passes in.");
    return s;
  }

  MapMotor(const Params& p, hevsim::Context& ctx) : p_(p) {
    map_ = ctx.create<hevsim::Map>(p.efficiency_map);
    if (map_->quantity() != "efficiency")
      throw ConfigError(p.efficiency_map.mark(), "efficiency_map.quantity",
                        "the motor needs an efficiency map (got " + map_->quantity() + ")");
    if (!(map_->y_axis().min < 0))
      throw ConfigError(p.efficiency_map.mark(), "efficiency_map.mirror_negative_y",
                        "the efficiency map has no negative torque, needed for regenerative braking; set "
                        "mirror_negative_y: true (got torque axis from " +
                            format_number(map_->y_axis().min) + ")");
    const hevsim::CsvTable t =
        hevsim::read_csv_table(p.torque_limits_file, Mark{p.torque_limits_file, 0, 0}, "torque_limits_file");
    const int si = t.index(p.speed_column), ti = t.index(p.torque_column);
    if (si < 0 || ti < 0) {
      throw ConfigError(Mark{p.torque_limits_file, 1, 1}, si < 0 ? "speed_column" : "torque_column",
                        t.no_column(si < 0 ? p.speed_column : p.torque_column));
    }
    lim_n_ = t.columns[si];
    lim_t_ = t.columns[ti];
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (!(lim_t_[r] >= 0))
        throw ConfigError(Mark{p.torque_limits_file, t.lines[r], 1}, "torque_column",
                          "peak torque must be >= 0 (got " + format_number(lim_t_[r]) + ")");
      if (r > 0 && !(lim_n_[r] > lim_n_[r - 1]))
        throw ConfigError(Mark{p.torque_limits_file, t.lines[r], 1}, "speed_column",
                          "speeds must be strictly increasing (got " + format_number(lim_n_[r]) + " after " +
                              format_number(lim_n_[r - 1]) + ")");
    }
    for (double& n : lim_n_) n *= p.speed_scale;
    for (double& t : lim_t_) t *= p.torque_scale;
    // Why a warning only: the map and the curve may come from files with different speed ranges.
    const double map_top = map_->x_axis().max;
    if (std::fabs(map_top - lim_n_.back()) > 1e-6 * std::max(1.0, lim_n_.back()))
      ctx.log().warn("efficiency map speed axis ends at " + format_number(map_top) +
                     " rpm but the scaled torque curve at " + format_number(lim_n_.back()) +
                     " rpm: check that the map's x_scale equals speed_scale");
    if (lim_n_.size() < 2)
      throw ConfigError(Mark{p.torque_limits_file, 1, 1}, "torque_limits_file",
                        "needs at least two rows (got " + std::to_string(lim_n_.size()) + ")");
    lim_index_ = hevsim::AxisIndex(lim_n_);
  }

  /// Peak torque at motor speed n; above the curve's last speed the last power is held (T ~ 1/n).
  double peak_torque(double n) const {
    if (n > lim_n_.back()) return lim_t_.back() * lim_n_.back() / n;
    if (n <= lim_n_.front()) return lim_t_.front();
    const std::size_t i = lim_index_.find(n);
    return lim_t_[i] + (n - lim_n_[i]) / (lim_n_[i + 1] - lim_n_[i]) * (lim_t_[i + 1] - lim_t_[i]);
  }

  hevsim::MotorStep step(double wheel_kw, double speed_mps, double max_regen_kw, double max_drive_kw) const override {
    hevsim::MotorStep s;
    if (!(speed_mps > 0) || wheel_kw == 0.0) {
      // Standing still (or no request): no power flows; any request is unmet or braked.
      if (wheel_kw > 0) s.shortfall_kw = wheel_kw;
      if (wheel_kw < 0) s.friction_brake_kw = -wheel_kw;
      return s;
    }
    const double eg = p_.gear_efficiency;
    const double omega = speed_mps / p_.wheel_radius_m * p_.gear_ratio;  // rad/s at the motor
    const double n = omega * 60.0 / (2.0 * M_PI);
    const double tmax = peak_torque(n);
    s.speed_rpm = n;
    if (wheel_kw > 0) {
      double mech = wheel_kw / eg;
      double torque = mech * 1000.0 / omega;
      double wheel = wheel_kw;
      if (torque > tmax) {
        torque = tmax;
        mech = torque * omega / 1000.0;
        wheel = mech * eg;
        s.shortfall_kw = wheel_kw - wheel;
      }
      double eff = map_->at(n, torque);
      double elec = mech / eff;
      const double cap = std::max(0.0, max_drive_kw);
      if (elec > cap) {
        // The smaller torque whose electrical input equals what the bus can supply: fixed point
        // T = cap eff(T) / omega (the efficiency varies slowly), bisection as the fallback.
        torque = torque_at_power(n, omega, torque, elec, cap, +1);
        mech = torque * omega / 1000.0;
        eff = torque > 0 ? map_->at(n, torque) : eff;
        // Why recompute mech from elec: keeps elec = mech / eff exact after the clamp to the cap.
        elec = std::min(torque > 0 ? mech / eff : 0.0, cap);
        mech = elec * eff;
        torque = mech * 1000.0 / omega;
        wheel = mech * eg;
        s.shortfall_kw = wheel_kw - wheel;
      }
      s.torque_nm = torque;
      s.wheel_kw = wheel;
      s.gear_loss_kw = mech - wheel;
      s.loss_kw = elec - mech;
    } else {
      const double brake = -wheel_kw;  // wheel-side braking power requested
      double mech = brake * eg;        // mechanical power into the motor after gear losses
      double torque = mech * 1000.0 / omega;
      if (torque > tmax) {
        torque = tmax;
        mech = torque * omega / 1000.0;
      }
      double eff = map_->at(n, -torque);
      double elec = mech * eff;
      double cap = std::max(0.0, max_regen_kw);
      if (p_.max_regen_power_kw > 0) cap = std::min(cap, p_.max_regen_power_kw);
      if (elec > cap) {
        // The smaller torque whose electrical output equals the cap. Fixed-point iteration
        // T = cap / (omega eff(T)) converges in a few steps because the efficiency varies slowly;
        // bisection (the output rises with torque) is the fallback.
        torque = torque_at_power(n, omega, torque, elec, cap, -1);
        mech = torque * omega / 1000.0;
        eff = torque > 0 ? map_->at(n, -torque) : eff;
        elec = std::min(mech * eff, cap);
        // Why recompute mech from elec: keeps elec = mech * eff exact after the clamp to the cap.
        mech = eff > 0 ? elec / eff : 0.0;
        torque = mech * 1000.0 / omega;
      }
      const double wheel_abs = mech / eg;
      s.torque_nm = -torque;
      s.wheel_kw = -wheel_abs;
      s.gear_loss_kw = wheel_abs - mech;
      s.loss_kw = mech - elec;
      s.friction_brake_kw = brake - wheel_abs;
    }
    s.elec_kw = s.wheel_kw + s.loss_kw + s.gear_loss_kw;  // the balance, exact by construction
    return s;
  }
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["efficiency_map_clamps"] = static_cast<unsigned long>(map_->clamp_count());
    return j;
  }

 private:
  /// The torque in [0, tmax] whose electrical power equals `cap` (kW), given the power `p_tmax`
  /// at tmax (> cap): sign +1 motoring
  /// (P = T w / eta(T)), -1 generating (P = T w eta(-T)); the power rises with torque. Fixed-point
  /// iteration converges in a few steps because the efficiency varies slowly; bisection is the
  /// fallback.
  double torque_at_power(double n, double omega, double tmax, double p_tmax, double cap, int sign) const {
    if (!(cap > 0)) return 0.0;
    auto eff = [&](double t) { return map_->at(n, sign * t); };
    auto power = [&](double t) { return sign > 0 ? t * omega / 1000.0 / eff(t) : t * omega / 1000.0 * eff(t); };
    double t = tmax * cap / p_tmax;
    bool converged = false;
    for (int it = 0; it < 30 && !converged; ++it) {
      const double tn = sign > 0 ? cap * 1000.0 * eff(t) / omega : cap * 1000.0 / (omega * eff(t));
      converged = std::fabs(tn - t) <= 1e-12 * std::max(1.0, t);
      t = std::min(tn, tmax);
    }
    if (!converged) {
      double lo = 0, hi = tmax;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (power(mid) > cap ? hi : lo) = mid;
      }
      t = lo;
    }
    return t;
  }

  Params p_;
  hevsim::Owned<hevsim::Map> map_;
  std::vector<double> lim_n_, lim_t_;
  hevsim::AxisIndex lim_index_;  // over lim_n_
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Motor, MapMotor, "motor.map",
              "Traction motor from an efficiency map and peak-torque curve behind a single-speed gear (eq. 4)")
