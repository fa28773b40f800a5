#pragma once
// Private to the policy file's writer and reader: the table of its arrays (name, element type,
// the member that holds it, the count the header's dimensions give it).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "policy_file.hpp"

namespace hevsim_sdp::detail {

enum class Type { u8, u16, u32, u64, f64 };

inline const char* type_name(Type t) {
  switch (t) {
    case Type::u8:
      return "u8";
    case Type::u16:
      return "u16";
    case Type::u32:
      return "u32";
    case Type::u64:
      return "u64";
    case Type::f64:
      return "f64";
  }
  return "?";
}
inline std::size_t type_size(Type t) { return t == Type::u8 ? 1 : t == Type::u16 ? 2 : t == Type::u32 ? 4 : 8; }

/// One array of a policy: its member (one of the typed vectors) and its element type.
struct ArrayRef {
  const char* name;
  Type type;
  void* vec;
  std::size_t count() const {
    switch (type) {
      case Type::u8:
        return static_cast<std::vector<std::uint8_t>*>(vec)->size();
      case Type::u16:
        return static_cast<std::vector<std::uint16_t>*>(vec)->size();
      case Type::u32:
        return static_cast<std::vector<std::uint32_t>*>(vec)->size();
      case Type::u64:
        return static_cast<std::vector<std::uint64_t>*>(vec)->size();
      case Type::f64:
        return static_cast<std::vector<double>*>(vec)->size();
    }
    return 0;
  }
  void resize(std::size_t n) const {
    switch (type) {
      case Type::u8:
        static_cast<std::vector<std::uint8_t>*>(vec)->resize(n);
        return;
      case Type::u16:
        static_cast<std::vector<std::uint16_t>*>(vec)->resize(n);
        return;
      case Type::u32:
        static_cast<std::vector<std::uint32_t>*>(vec)->resize(n);
        return;
      case Type::u64:
        static_cast<std::vector<std::uint64_t>*>(vec)->resize(n);
        return;
      case Type::f64:
        static_cast<std::vector<double>*>(vec)->resize(n);
        return;
    }
  }
  void* data() const {
    switch (type) {
      case Type::u8:
        return static_cast<std::vector<std::uint8_t>*>(vec)->data();
      case Type::u16:
        return static_cast<std::vector<std::uint16_t>*>(vec)->data();
      case Type::u32:
        return static_cast<std::vector<std::uint32_t>*>(vec)->data();
      case Type::u64:
        return static_cast<std::vector<std::uint64_t>*>(vec)->data();
      case Type::f64:
        return static_cast<std::vector<double>*>(vec)->data();
    }
    return nullptr;
  }
};

/// Every array of a policy, in file order.
inline std::vector<ArrayRef> array_table(Policy& p) {
  return {{"state_of_bin", Type::u32, &p.state_of_bin},
          {"bin_of_state", Type::u32, &p.bin_of_state},
          {"visits", Type::u64, &p.visits},
          {"transition_row", Type::u32, &p.transition_row},
          {"transition_col", Type::u32, &p.transition_col},
          {"transition_count", Type::u64, &p.transition_count},
          {"fuel_kw", Type::f64, &p.fuel_kw},
          {"battery_kw", Type::f64, &p.battery_kw},
          {"allowed", Type::u8, &p.allowed},
          {"mode_after", Type::u32, &p.mode_after},
          {"value_kwh", Type::f64, &p.value_kwh},
          {"decision_row", Type::u32, &p.decision_row},
          {"decision_soc_pct", Type::f64, &p.decision_soc_pct},
          {"decision_control", Type::u16, &p.decision_control}};
}

std::string escape(const std::string& s);

}  // namespace hevsim_sdp::detail
