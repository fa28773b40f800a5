// strategy.power_split_rules: the rule-based energy management of ADVISOR's PTC_PRIUS_JPN for an
// input power-split (powertrain.power_split; data/components/power_split_prius_example/MODEL.md,
// "Engine": the operating line, cs_min_pwr, electric launch, minimum off time, SOC window).
// Per interval, with wheel power P_w, speed v and SOC:
//   request   P_e = max(P_w, 0) + k_c (SOC_target - SOC)       (k_c: charge_power_kw_per_pct)
//   forced on SOC < engine_on_soc_pct, or the engine off is not feasible here (MG1 would
//             overspeed, or MG2 and the battery cannot carry the load)
//   on        forced, or v > electric_launch_speed_mps, or P_e > engine_on_power_kw; but not above
//             soc_high_pct, and not within min_off_time_s of the last stop (unless forced)
//   point     on the operating line at P_e within the line's powers (the nearest feasible power,
//             searched in line_search_step_kw steps); P_w <= 0 while the engine must turn: fuel cut
//             at the line's lowest speed; below soc_low_pct the line's highest feasible power.
// Feasibility is the powertrain's own (Powertrain::evaluate), the battery's present discharge
// limit included (a point that asks more is passed over for more engine power).
#include <algorithm>
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>

namespace {

using hevsim::ConfigError;
using hevsim::format_number;
using hevsim::Mark;

class PowerSplitRules final : public hevsim::Strategy {
 public:
  struct Params {
    std::string operating_line_file;
    double electric_launch_speed_mps, engine_on_power_kw, engine_on_soc_pct, soc_low_pct, soc_high_pct, soc_target_pct,
        min_off_time_s, charge_power_kw_per_pct, line_search_step_kw;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("operating_line_file", &Params::operating_line_file,
           "The engine's operating line: CSV of power_w, speed_rad_s, torque_nm (ADVISOR cs_fc_*_opt).");
    s.number("electric_launch_speed_mps", &Params::electric_launch_speed_mps, "m/s",
             "Below this speed the car may drive on MG2 alone.")
        .def(12.5)
        .ge(0)
        .le(100)
        .reason("PTC_PRIUS_JPN cs_electric_launch_spd: 45 km/h.");
    s.number("engine_on_power_kw", &Params::engine_on_power_kw, "kW",
             "Above this engine power request (wheel power plus the charge request) the engine runs.")
        .def(6.0)
        .ge(0)
        .le(1000)
        .reason("PTC_PRIUS_JPN cs_min_pwr: 6 kW.");
    s.number("engine_on_soc_pct", &Params::engine_on_soc_pct, "%", "Below this SOC the engine runs.")
        .def(50.0)
        .ge(0)
        .le(100)
        .reason("PTC_PRIUS_JPN cs_eng_on_soc: 0.5.");
    s.number("soc_low_pct", &Params::soc_low_pct, "%", "Below this SOC the engine gives the line's most power.")
        .def(45.0)
        .ge(0)
        .lt(100)
        .reason("PTC_PRIUS_JPN cs_lo_soc: 0.45.");
    s.number("soc_high_pct", &Params::soc_high_pct, "%", "Above this SOC the engine runs only when it must.")
        .def(75.0)
        .gt(0)
        .le(100)
        .reason("PTC_PRIUS_JPN cs_hi_soc: 0.75.");
    s.number("soc_target_pct", &Params::soc_target_pct, "%", "SOC the charge request steers to.")
        .def(60.0)
        .ge(0)
        .le(100)
        .reason("PTC_PRIUS_JPN cs_target_soc: 0.6.");
    s.number("min_off_time_s", &Params::min_off_time_s, "s", "The engine stays off this long after a stop.")
        .def(3.0)
        .ge(0)
        .le(3600)
        .reason("PTC_PRIUS_JPN cs_min_off_time: 3 s.");
    s.number("charge_power_kw_per_pct", &Params::charge_power_kw_per_pct, "kW/%",
             "Engine power added per % of SOC below the target (taken off above it).")
        .def(2.0)
        .ge(0)
        .le(100)
        .reason(
            "Not in PTC_PRIUS_JPN (its charge logic lives in ADVISOR's Simulink block); 2 kW per % ends UDDS, HWFET "
            "and JN1015 within 1.5 % of the target from 60 % (0.5-3 tried: docs/architectures.md).");
    s.number("line_search_step_kw", &Params::line_search_step_kw, "kW",
             "Step of the search along the operating line for a feasible power.")
        .def(0.5)
        .gt(0)
        .le(100)
        .reason("Not in the data; 0.5 kW is below the line's spacing (3-20 kW) and keeps the search short.");
    s.rule([](const Params& p, hevsim::SpecChecker& out) {
      if (!(p.soc_low_pct < p.soc_high_pct))
        out.error("soc_low_pct", "must be below soc_high_pct = " + format_number(p.soc_high_pct) + " (got " +
                                     format_number(p.soc_low_pct) + ")");
    });
    return s;
  }

  PowerSplitRules(const Params& p, hevsim::Context&) : p_(p) {
    const hevsim::CsvTable t =
        hevsim::read_csv_table(p.operating_line_file, Mark{p.operating_line_file, 0, 0}, "operating_line_file");
    auto col = [&](const char* name) {
      const int i = t.index(name);
      if (i < 0) throw ConfigError(Mark{t.file, 1, 1}, "operating_line_file", t.no_column(name));
      return t.columns[static_cast<std::size_t>(i)];
    };
    line_p_ = col("power_w");
    for (double& x : line_p_) x /= 1000.0;
    line_w_ = col("speed_rad_s");
    line_t_ = col("torque_nm");
    if (line_p_.size() < 2 || !hevsim::strictly_increasing(line_p_) || !(line_p_.front() > 0))
      throw ConfigError(Mark{t.file, 1, 1}, "operating_line_file", "needs at least two increasing powers above 0");
  }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (layout(plan.controls) == Layout::none)
      report.error("type",
                   "strategy.power_split_rules commands engine_speed_cmd_rad_s and engine_torque_cmd_nm, or "
                   "engine_power_cmd_kw (powertrain.power_split); powertrain '" +
                       plan.powertrain_type + "' offers neither");
  }

  void prepare(const hevsim::Plan& plan) override {
    layout_ = layout(plan.controls);
    if (layout_ == Layout::none) throw hevsim::RuntimeError("strategy.power_split_rules: no engine-point control");
    pt_ = plan.powertrain;
    battery_ = plan.battery;
    on_ = false;
    off_since_ = -1e18;
    on_s_ = cut_s_ = 0;
    starts_ = passed_over_ = 0;
  }

  hevsim::StrategyOutput decide(const hevsim::StrategyInput& in) override {
    hevsim::StrategyOutput o;
    o.mode = 1;
    const std::size_t k = in.step;
    const hevsim::Control off = command(Kind::off, 0);
    const bool off_ok = usable(k, off);
    const bool forced = in.soc_pct < p_.engine_on_soc_pct || !off_ok;
    const double request =
        std::max(in.wheel_power_kw, 0.0) + p_.charge_power_kw_per_pct * (p_.soc_target_pct - in.soc_pct);
    bool want = forced || in.speed_mps > p_.electric_launch_speed_mps || request > p_.engine_on_power_kw;
    if (!forced && (in.soc_pct > p_.soc_high_pct || in.time_s - off_since_ < p_.min_off_time_s - 1e-9)) want = false;
    hevsim::Control c = off;
    bool on = false;
    if (want && in.wheel_power_kw <= 0 && !forced) {
      want = false;  // coasting or braking and free to stop: MG2 regenerates
    } else if (want && in.wheel_power_kw <= 0 && usable(k, command(Kind::fuel_cut, 0))) {
      c = command(Kind::fuel_cut, 0);  // the engine must turn: no fuel
      cut_s_ += in.dt_s;
      on = true;
    } else if (want) {
      const double target = in.soc_pct < p_.soc_low_pct ? line_p_.back() : request;
      on = on_line(k, target, c);
      if (on) on_s_ += in.dt_s;
    }
    if (!on) c = off;
    if (on && !on_) ++starts_;
    if (!on && on_) off_since_ = in.time_s;
    on_ = on;
    o.control = c;
    return o;
  }

  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["engine_on_s"] = on_s_;
    j["engine_fuel_cut_s"] = cut_s_;
    j["engine_starts"] = static_cast<unsigned long>(starts_);
    j["points_passed_over"] = static_cast<unsigned long>(passed_over_);
    return j;
  }

 private:
  enum class Layout { none, grid, line };
  enum class Kind { off, fuel_cut, power };

  static Layout layout(const std::vector<hevsim::ControlVariable>& v) {
    if (v.size() == 2 && v[0].name == "engine_speed_cmd_rad_s" && v[1].name == "engine_torque_cmd_nm")
      return Layout::grid;
    if (v.size() == 1 && v[0].name == "engine_power_cmd_kw") return Layout::line;
    return Layout::none;
  }

  /// The control for engine off, fuel cut at the line's lowest speed, or power `kw` on the line.
  hevsim::Control command(Kind kind, double kw) const {
    hevsim::Control c;
    if (layout_ == Layout::line) {
      c.value[0] = kind == Kind::off ? 0.0 : kind == Kind::fuel_cut ? -1.0 : kw;
    } else if (kind == Kind::fuel_cut) {
      c.value[0] = line_w_.front();
      c.value[1] = -1.0;
    } else if (kind == Kind::power) {
      c.value[0] = hevsim::interp1(line_p_, line_w_, kw);
      c.value[1] = hevsim::interp1(line_p_, line_t_, kw);
    }
    return c;
  }

  /// Feasible here, and within the battery's present discharge limit.
  bool usable(std::size_t k, const hevsim::Control& c) const {
    hevsim::Flows f;
    pt_->evaluate(k, 0, c, f);
    return f.feasible && (!battery_ || f.battery_kw <= battery_->max_discharge_kw());
  }

  /// The feasible line power nearest `kw` (first the ones above it: more engine power spares the
  /// battery); false when none is.
  bool on_line(std::size_t k, double kw, hevsim::Control& c) {
    const double lo = line_p_.front(), hi = line_p_.back(), want = std::clamp(kw, lo, hi);
    auto try_at = [&](double x) {
      const hevsim::Control t = command(Kind::power, x);
      if (usable(k, t)) {
        c = t;
        return true;
      }
      ++passed_over_;
      return false;
    };
    if (try_at(want)) return true;
    double up = want, down = want;
    while (up < hi || down > lo) {
      if (up < hi && try_at(up = std::min(hi, up + p_.line_search_step_kw))) return true;
      if (down > lo && try_at(down = std::max(lo, down - p_.line_search_step_kw))) return true;
    }
    return false;
  }

  Params p_;
  std::vector<double> line_p_, line_w_, line_t_;
  Layout layout_ = Layout::none;
  const hevsim::Powertrain* pt_ = nullptr;
  const hevsim::Battery* battery_ = nullptr;
  bool on_ = false;
  double off_since_ = -1e18, on_s_ = 0, cut_s_ = 0;
  std::size_t starts_ = 0, passed_over_ = 0;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Strategy, PowerSplitRules, "strategy.power_split_rules",
              "Rule-based power-split control after ADVISOR's PTC_PRIUS_JPN: electric launch, engine on its operating "
              "line, SOC window")
