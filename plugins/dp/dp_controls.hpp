#pragma once
// strategy.dp's decision set, from the powertrain's control space (plugin-internal).
//   - A powertrain that declares joint points (Powertrain::control_points(): engine off, or on at
//     a (speed, torque) point of a grid) gives them as they are; each point's feasibility per
//     interval comes from evaluate(). `controls` and `control_levels` pick values of one variable,
//     which such a set does not factor into, so they are refused there.
//   - Otherwise: values of the first control variable (`controls`, in its unit or as dSOC per
//     period; `control_levels` evenly spaced over its range; else its candidates) times every
//     combination of the further variables' candidates (a gear). Values outside the first
//     variable's range are dropped, each with its reason.
#include <cmath>
#include <hevsim/diagnostics.hpp>
#include <hevsim/json.hpp>
#include <hevsim/roles.hpp>
#include <string>
#include <vector>

#include "dp_policy.hpp"

namespace hevsim_dp {

/// What the scenario asks of the decision set (strategy.dp's parameters of that name).
struct ControlRequest {
  std::string control_unit = "native";
  std::vector<double> controls;
  int control_levels = 0;
  double decision_period_s = 1;
};

struct ControlSet {
  std::vector<hevsim::Control> set;
  std::vector<double> given;  ///< the `controls` value of each member (its first value for joint points)
  hevsim::Json dropped = hevsim::Json::array();
  std::string error;   ///< non-empty: no usable set
  bool joint = false;  ///< the powertrain's declared joint points
};

/// Every stage holds stages x controls evaluations; the policy's index holds the controls.
constexpr std::size_t kMaxDecisions = 4096;

inline ControlSet joint_control_set(const ControlRequest& req, const hevsim::Plan& plan) {
  ControlSet out;
  out.joint = true;
  if (!req.controls.empty() || req.control_levels > 0 || req.control_unit != "native") {
    out.error = "powertrain '" + plan.powertrain_type + "' declares " +
                std::to_string(plan.powertrain->control_points().size()) +
                " joint control points (its own parameters set them); `controls`, `control_levels` and "
                "`control_unit` pick values of one variable and do not apply";
    return out;
  }
  out.set = plan.powertrain->control_points();
  for (const auto& c : out.set) out.given.push_back(c.value[0]);
  return out;
}

/// The values of the first variable the request names, in its own unit (`kept`: as given).
inline void first_values(const ControlRequest& req, const hevsim::Plan& plan, std::vector<double>& values,
                         std::vector<double>& kept, hevsim::Json& dropped) {
  const hevsim::ControlVariable& v0 = plan.controls.front();
  std::vector<double> given;
  if (!req.controls.empty())
    given = req.controls;
  else if (req.control_levels > 0)
    for (int i = 0; i < req.control_levels; ++i)
      given.push_back(req.control_levels == 1 ? v0.min : v0.min + (v0.max - v0.min) * i / (req.control_levels - 1));
  else
    given = v0.candidates;
  const double period_h = req.decision_period_s / 3600.0;
  const double cap_kwh = plan.battery ? plan.battery->capacity_kwh() : 0.0;
  for (double u : given) {
    const double x = req.control_unit == "dsoc_pct" ? u / 100.0 * cap_kwh / period_h : u;
    const double tol = 1e-12 * std::max(1.0, std::fabs(v0.max));
    if (x > v0.max + tol || x < v0.min - tol) {
      hevsim::Json d = hevsim::Json::object();
      d["control"] = u;
      d["value"] = x;
      if (v0.unit == "kW") d["power_kw"] = x;
      d["reason"] = x > v0.max
                        ? "above the " + v0.name + " maximum of " + hevsim::format_number(v0.max) + " " + v0.unit
                        : "below the " + v0.name + " minimum of " + hevsim::format_number(v0.min) + " " + v0.unit;
      dropped.push_back(d);
      continue;
    }
    kept.push_back(u);
    values.push_back(x);
  }
}

inline ControlSet control_set(const ControlRequest& req, const hevsim::Plan& plan) {
  ControlSet out;
  if (plan.controls.empty()) {
    out.error = "powertrain '" + plan.powertrain_type + "' offers no control to decide";
    return out;
  }
  if (plan.powertrain && !plan.powertrain->control_points().empty()) {
    out = joint_control_set(req, plan);
  } else {
    const hevsim::ControlVariable& v0 = plan.controls.front();
    if (req.control_unit != "native" && v0.unit != "kW") {
      out.error = "control_unit " + req.control_unit + " needs a control in kW; powertrain '" + plan.powertrain_type +
                  "' decides '" + v0.name + "' [" + (v0.unit.empty() ? std::string("-") : v0.unit) + "]";
      return out;
    }
    if (req.control_unit == "dsoc_pct" && !plan.battery) {
      out.error = "control_unit dsoc_pct needs a battery";
      return out;
    }
    std::vector<double> values, kept;
    first_values(req, plan, values, kept, out.dropped);
    if (values.empty()) {
      out.error = "no control is within the range of '" + v0.name + "' (" + hevsim::format_number(v0.min) + " .. " +
                  hevsim::format_number(v0.max) + " " + v0.unit + ")";
      return out;
    }
    // Further variables: every combination of their candidates.
    std::vector<hevsim::Control> combos(1);
    for (std::size_t vi = 1; vi < plan.controls.size(); ++vi) {
      std::vector<hevsim::Control> next;
      for (const auto& c : combos)
        for (double x : plan.controls[vi].candidates) {
          hevsim::Control d = c;
          d.value[vi] = x;
          next.push_back(d);
        }
      combos = std::move(next);
    }
    for (std::size_t i = 0; i < values.size(); ++i)
      for (const auto& c : combos) {
        hevsim::Control d = c;
        d.value[0] = values[i];
        out.set.push_back(d);
        out.given.push_back(kept[i]);
      }
  }
  if (out.error.empty() && out.set.size() > kMaxDecisions)
    out.error = std::to_string(out.set.size()) + " control combinations; at most " + std::to_string(kMaxDecisions);
  return out;
}

}  // namespace hevsim_dp
