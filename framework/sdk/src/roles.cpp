#include <cmath>
#include <hevsim/checks.hpp>
#include <hevsim/logger.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/roles.hpp>

namespace hevsim {

// Key functions: defined here so vtables and type info live in the SDK library.
PluginBase::~PluginBase() = default;
PlantReport::~PlantReport() = default;
ReportStream::~ReportStream() = default;
Context::~Context() = default;
Logger::~Logger() = default;
Bus::~Bus() = default;

bool CycleTrace::source_of(std::size_t k, Mark& at, std::string& key) const {
  const Source* src = nullptr;
  for (const auto& s : sources)
    if (s.first_sample <= k) src = &s;
  if (!src) return false;
  key = src->key;
  const std::size_t i = k - src->first_sample;
  at = Mark{src->file, !src->file.empty() && i < src->lines.size() ? src->lines[i] : 0, 0};
  if (at.line > 0) at.col = 1;
  return !src->file.empty() ? at.line > 0 : !key.empty();
}

const Channel* find_channel(const std::vector<Channel>& channels, const std::string& name) {
  for (const Channel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

const double* OperatingPoint::channel(const std::string& n) const {
  for (const ChannelValue& c : channels)
    if (c.name == n) return &c.value;
  return nullptr;
}

OperatingPoint operating_point(const Demand& d, std::size_t k) {
  OperatingPoint p;
  p.at = d.at;
  auto at = [k](const std::vector<double>& v) { return k < v.size() ? v[k] : 0.0; };
  p.speed_mps = at(d.speed_mps);
  p.accel_mps2 = at(d.accel_mps2);
  p.wheel_force_n = at(d.wheel_force_n);
  p.wheel_power_kw = at(d.wheel_power_kw);
  p.power_kw = at(d.power_kw);
  for (const Channel& c : d.channels) p.channels.push_back({c.name, at(c.values)});
  return p;
}

void Powertrain::evaluate_at(const OperatingPoint&, std::size_t, const Control&, Flows&) const {
  throw RuntimeError(
      "this powertrain does not evaluate operating points away from a trip (Powertrain::evaluate_at is not "
      "implemented)");
}

std::string Plan::digest(const std::string& key) const {
  for (const auto& d : digests)
    if (d.first == key) return d.second;
  return "";
}

const char* to_string(EngineState s) {
  switch (s) {
    case EngineState::off:
      return "off";
    case EngineState::fired:
      return "fired";
    case EngineState::delivering:
      return "delivering";
  }
  return "?";
}

void Battery::reset_to(double soc_pct) {
  throw RuntimeError("this battery model cannot start a run at a stated SOC (" + std::to_string(soc_pct) +
                     " %): it has no reset_to()");
}

bool Battery::predict(double soc_pct, double power_kw, double dt_s, double& soc_next) const {
  const BatteryStep s = predict_step(soc_pct, power_kw, dt_s);
  soc_next = s.soc_pct;
  return std::fabs(s.unmet_kw) <= 1e-9 * std::max(1.0, std::fabs(power_kw));
}

void Battery::predict_many(const double* soc_pct, std::size_t n, double power_kw, double dt_s, double* soc_next) const {
  for (std::size_t i = 0; i < n; ++i) {
    double out = std::nan("");
    if (soc_pct[i] == soc_pct[i]) predict(soc_pct[i], power_kw, dt_s, out);
    soc_next[i] = out;
  }
}

BatteryStepTable::~BatteryStepTable() = default;

namespace {
class GenericStepTable final : public BatteryStepTable {
 public:
  GenericStepTable(const Battery& b, const double* soc, std::size_t n) : b_(b), soc_(soc, soc + n) {}
  void step(double power_kw, double dt_s, std::size_t first, std::size_t count, double* soc_next) const override {
    b_.predict_many(soc_.data() + first, count, power_kw, dt_s, soc_next);
  }
  void step(double power_kw, double dt_s, std::size_t first, std::size_t count, double* soc_next,
            double* unmet_kw) const override {
    for (std::size_t j = 0; j < count; ++j) {
      const double soc = soc_[first + j];
      if (!(soc == soc)) {
        soc_next[j] = soc;
        unmet_kw[j] = 0;
        continue;
      }
      const BatteryStep s = b_.predict_step(soc, power_kw, dt_s);
      soc_next[j] = s.soc_pct;
      unmet_kw[j] = s.unmet_kw;
    }
  }
  std::size_t size() const override { return soc_.size(); }

 private:
  const Battery& b_;
  std::vector<double> soc_;
};
}  // namespace

std::unique_ptr<BatteryStepTable> Battery::prepare_states(const double* soc_pct, std::size_t n) const {
  return std::make_unique<GenericStepTable>(*this, soc_pct, n);
}

std::vector<Control> candidate_controls(const Powertrain& pt) {
  std::vector<Control> out = pt.control_points();
  if (!out.empty()) return out;
  const std::vector<ControlVariable> vars = pt.control_space();
  if (vars.empty()) return out;
  out.resize(1);
  for (std::size_t vi = 0; vi < vars.size() && vi < kMaxControls; ++vi) {
    std::vector<Control> next;
    next.reserve(out.size() * vars[vi].candidates.size());
    for (const Control& c : out)
      for (double x : vars[vi].candidates) {
        Control d = c;
        d.value[vi] = x;
        next.push_back(d);
      }
    out = std::move(next);
  }
  return out;
}

std::size_t TimeSeries::add_column(const std::string& name) {
  names_.push_back(name);
  cols_.emplace_back();
  return cols_.size() - 1;
}

const std::vector<double>* TimeSeries::column(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return &cols_[i];
  return nullptr;
}

void TimeSeries::reserve(std::size_t n) {
  for (auto& c : cols_) c.reserve(n);
}

}  // namespace hevsim
