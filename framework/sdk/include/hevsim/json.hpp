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
  /// Appends a member without looking for one of that name (turns null into an object): for a
  /// reader that has ruled out duplicate keys itself, so that a wide object costs no search.
  void add_member(std::string key, Json v) {
    if (kind_ == Kind::null) kind_ = Kind::object;
    members_.emplace_back(std::move(key), std::move(v));
  }
  /// Gives back the spare capacity of a finished array or object (a reader's last step for it).
  void shrink_to_fit() {
    elements_.shrink_to_fit();
    members_.shrink_to_fit();
  }
  const std::vector<std::pair<std::string, Json>>& members() const { return members_; }
  const std::vector<Json>& elements() const { return elements_; }
  /// Mutable members and elements, for moving parts of a large tree instead of copying them.
  std::vector<std::pair<std::string, Json>>& members() { return members_; }
  std::vector<Json>& elements() { return elements_; }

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
