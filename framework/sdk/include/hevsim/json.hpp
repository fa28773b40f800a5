#pragma once
/// A small ordered JSON value for summaries; no third-party types in the public API.
#include <hevsim/export.hpp>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

class Json {
 public:
  enum class Kind { null, boolean, number, string, array, object };
  Json() = default;
  Json(double d) : kind_(Kind::number), num_(d) {}
  Json(int i) : kind_(Kind::number), num_(i) {}
  Json(long i) : kind_(Kind::number), num_(static_cast<double>(i)) {}
  Json(long long i) : kind_(Kind::number), num_(static_cast<double>(i)) {}
  Json(unsigned long i) : kind_(Kind::number), num_(static_cast<double>(i)) {}
  Json(unsigned long long i) : kind_(Kind::number), num_(static_cast<double>(i)) {}
  Json(bool b) : kind_(Kind::boolean), bool_(b) {}
  Json(const char* s) : kind_(Kind::string), str_(s) {}
  Json(std::string s) : kind_(Kind::string), str_(std::move(s)) {}
  static Json object() {
    Json j;
    j.kind_ = Kind::object;
    return j;
  }
  static Json array() {
    Json j;
    j.kind_ = Kind::array;
    return j;
  }

  Kind kind() const { return kind_; }
  bool is_object() const { return kind_ == Kind::object; }
  double number() const { return num_; }
  bool boolean() const { return bool_; }
  const std::string& string() const { return str_; }
  /// Object member access; creates the member (and turns null into an object).
  Json& operator[](const std::string& key);
  const Json* find(const std::string& key) const;
  /// Dotted-path lookup ("energy.fuel_kwh"); nullptr when absent.
  const Json* find_path(const std::string& dotted) const;
  void push_back(Json v);
  const std::vector<std::pair<std::string, Json>>& members() const { return members_; }
  const std::vector<Json>& elements() const { return elements_; }

  /// Serialises; numbers as hevsim::put_number writes them (round-trip exact); NaN/inf as null.
  /// Reading JSON back is the matrix library's (matrix::parse_json, nlohmann-json, within limits).
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;
  Kind kind_ = Kind::null;
  double num_ = 0;
  bool bool_ = false;
  std::string str_;
  std::vector<Json> elements_;
  std::vector<std::pair<std::string, Json>> members_;
};

}  // namespace hevsim
HEVSIM_SDK_API_END
