#pragma once
// Kernel-private: digests of a resolved scenario's sections, so that something trained on one
// scenario (strategy.sdp's policy file) can be told whether it fits another (Plan::digest).
#include <hevsim/value.hpp>
#include <string>
#include <utility>
#include <vector>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// The digest of a resolved section: FNV-1a 64, as 16 hex digits, of its canonical text: map keys
/// sorted, numbers by their shortest round-trip text (so `0.90` and `0.9` agree), every scalar
/// that names a regular file by the file's size and contents (so the same data at another path
/// agrees, and the same path with other data does not), keys beginning with `initial_` left out
/// (a battery's initial SOC is a starting state, not a property of the plant).
std::string section_digest(const Value& section);

/// The sections a plant's behaviour depends on, in this order: simulation, vehicle, powertrain,
/// battery (those the scenario has), each with its digest.
std::vector<std::pair<std::string, std::string>> plant_digests(const Value& resolved);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
