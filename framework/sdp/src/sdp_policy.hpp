#pragma once
// Private to the SDP library: a trained policy as the policy file's bytes
// (plugins/sdp/policy_file.hpp), and the report's text and JSON.
#include <string>
#include <vector>

#include "kernel/plant.hpp"
#include "sdp/decisions.hpp"
#include "sdp/model.hpp"
#include "sdp/policy_file.hpp"
#include "sdp/sdp.hpp"

namespace hevsim::sdp {

/// What the policy file is made of.
struct PolicyInputs {
  const SdpSpec& spec;
  const kernel::Plant& plant;
  const Chain& chain;
  const StageTable& table;
  const std::vector<Control>& controls;
  std::size_t fallback;
  const Solution& solution;
  const Decisions& decisions;
  const std::vector<std::pair<std::string, std::size_t>>& training;  ///< cycle and intervals
};

hevsim_sdp::Policy make_policy(const PolicyInputs& in);
std::string policy_bytes(const PolicyInputs& in);

}  // namespace hevsim::sdp
