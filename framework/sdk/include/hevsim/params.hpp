#pragma once
/// Parameters declared once: key, unit, default, range and help for each field of a plugin's
/// `Params` struct. The kernel derives parsing, defaults, validation, `hevsim plugins describe`,
/// the JSON Schema and the reference docs from this one declaration.
#include <cstdint>
#include <functional>
#include <hevsim/export.hpp>
#include <hevsim/value.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// What a parameter holds; decides how its YAML value is parsed and checked.
enum class ParamKind {
  number,        ///< double
  integer,       ///< std::int64_t / int
  boolean,       ///< bool (`true` / `false` only)
  string,        ///< std::string
  choice,        ///< std::string restricted to `choices`
  path,          ///< std::string, resolved against the file that names it
  number_list,   ///< std::vector<double>
  string_list,   ///< std::vector<std::string>
  section,       ///< a nested plugin section `{type: role.name, ...}` (Value)
  section_list,  ///< a list of nested plugin sections (std::vector<Value>)
  group,         ///< a nested map of parameters declared by their own spec (no `type`), e.g. `coefficients:`
};

const char* to_string(ParamKind k);

class ParamSpec;

/// The declaration of one parameter.
struct ParamInfo {
  ParamInfo() = default;
  ParamInfo(std::string k, ParamKind kd, std::string u, std::string h)
      : key(std::move(k)), kind(kd), unit(std::move(u)), help(std::move(h)) {}
  std::string key;
  ParamKind kind = ParamKind::number;
  std::string unit;  ///< "" when dimensionless
  std::string help;
  bool has_default = false;
  Value default_value;  ///< the default, as configuration text (valid when has_default)
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;
  std::size_t min_items = 0;         ///< lists: minimum length
  std::vector<std::string> choices;  ///< choice: the allowed words
  std::string role;                  ///< section kinds: the role nested plugins must have
  std::string reason;                ///< why the default is what it is (modeling choice)
  /// May be left out, and has no default: the field stays empty (std::optional) and the key is
  /// absent from the resolved scenario. Cross-parameter rules say which combinations are allowed.
  bool optional = false;
  std::shared_ptr<const ParamSpec> group;  ///< group kind: the nested map's parameters
  /// Used only while the sibling key `only_with_key` holds one of `only_with_values` (output's
  /// every_n with timeseries: every_n): given otherwise, the key is an error (it would be
  /// ignored), and its default is not filled in. Empty: always used.
  std::string only_with_key;
  std::vector<std::string> only_with_values;
};

/// Reports a cross-parameter problem against the key it names.
class SpecChecker {
 public:
  virtual ~SpecChecker() = default;
  virtual void error(const std::string& key, const std::string& message) = 0;
};

/// Type-erased parameter declaration list; Spec<P> adds typed binding.
class ParamSpec {
 public:
  using Binder = std::function<void(void* params, const Value& v)>;
  using Check = std::function<void(const void* params, SpecChecker& out)>;

  const std::vector<ParamInfo>& params() const { return params_; }
  const ParamInfo* find(const std::string& key) const;
  /// Fills a params object from an already validated, default-filled map.
  void apply(void* params, const Value& resolved) const;
  /// Runs cross-parameter checks on a bound params object.
  void check(const void* params, SpecChecker& out) const;
  bool has_checks() const { return !checks_.empty(); }

 protected:
  ParamInfo& add(ParamInfo info, Binder binder);
  std::vector<ParamInfo> params_;
  std::vector<Binder> binders_;
  std::vector<Check> checks_;
};

/// Fluent refinement of the parameter just declared.
class ParamBuilder {
 public:
  explicit ParamBuilder(ParamInfo& p) : p_(&p) {}
  ParamBuilder& def(double v);
  ParamBuilder& def(int v) { return def(static_cast<double>(v)); }
  ParamBuilder& def(bool v);
  ParamBuilder& def(const char* v);
  ParamBuilder& def(const std::string& v) { return def(v.c_str()); }
  ParamBuilder& def(const std::vector<double>& v);
  /// Default of an empty list / absent section.
  ParamBuilder& def_empty();
  ParamBuilder& gt(double v) {
    p_->min = v;
    p_->min_exclusive = true;
    return *this;
  }
  ParamBuilder& ge(double v) {
    p_->min = v;
    p_->min_exclusive = false;
    return *this;
  }
  ParamBuilder& lt(double v) {
    p_->max = v;
    p_->max_exclusive = true;
    return *this;
  }
  ParamBuilder& le(double v) {
    p_->max = v;
    p_->max_exclusive = false;
    return *this;
  }
  ParamBuilder& min_items(std::size_t n) {
    p_->min_items = n;
    return *this;
  }
  /// Used only while the sibling `key` holds one of `values` (see ParamInfo::only_with_key).
  ParamBuilder& only_with(const std::string& key, std::vector<std::string> values) {
    p_->only_with_key = key;
    p_->only_with_values = std::move(values);
    return *this;
  }
  /// Why this default was chosen (shown in describe and the docs).
  ParamBuilder& reason(const std::string& r) {
    p_->reason = r;
    return *this;
  }

 private:
  ParamInfo* p_;
};

/// Typed parameter spec for a plain struct P whose field names are the YAML keys.
template <class P>
class Spec : public ParamSpec {
 public:
  ParamBuilder number(const std::string& key, double P::*f, const std::string& unit, const std::string& help) {
    return bind_scalar(key, ParamKind::number, unit, help, [f](void* p, const Value& v) {
      double d = 0;
      v.parse_double(d);
      static_cast<P*>(p)->*f = d;
    });
  }
  template <class I, std::enable_if_t<std::is_integral<I>::value && !std::is_same<I, bool>::value, int> = 0>
  ParamBuilder integer(const std::string& key, I P::*f, const std::string& unit, const std::string& help) {
    return bind_scalar(key, ParamKind::integer, unit, help, [f](void* p, const Value& v) {
      std::int64_t i = 0;
      v.parse_int(i);
      static_cast<P*>(p)->*f = static_cast<I>(i);
    });
  }
  ParamBuilder boolean(const std::string& key, bool P::*f, const std::string& help) {
    return bind_scalar(key, ParamKind::boolean, "", help, [f](void* p, const Value& v) {
      bool b = false;
      v.parse_bool(b);
      static_cast<P*>(p)->*f = b;
    });
  }
  ParamBuilder string(const std::string& key, std::string P::*f, const std::string& help) {
    return bind_scalar(key, ParamKind::string, "", help, text_binder(f));
  }
  ParamBuilder choice(const std::string& key, std::string P::*f, std::vector<std::string> choices,
                      const std::string& help) {
    ParamInfo info{key, ParamKind::choice, "", help};
    info.choices = std::move(choices);
    return ParamBuilder(add(std::move(info), text_binder(f)));
  }
  /// A file path; relative paths are resolved against the file that names them.
  ParamBuilder path(const std::string& key, std::string P::*f, const std::string& help) {
    return bind_scalar(key, ParamKind::path, "", help, text_binder(f));
  }
  /// A number that may be left out (no default); absent leaves the field empty.
  ParamBuilder optional_number(const std::string& key, std::optional<double> P::*f, const std::string& unit,
                               const std::string& help) {
    ParamInfo info{key, ParamKind::number, unit, help};
    info.optional = true;
    return ParamBuilder(add(std::move(info), [f](void* p, const Value& v) {
      double d = 0;
      v.parse_double(d);
      static_cast<P*>(p)->*f = d;
    }));
  }
  /// A nested map of parameters declared by `sub` (no `type` key), that may be left out.
  template <class G>
  ParamBuilder group(const std::string& key, std::optional<G> P::*f, const Spec<G>& sub, const std::string& help) {
    ParamInfo info{key, ParamKind::group, "", help};
    info.optional = true;
    info.group = std::make_shared<Spec<G>>(sub);
    return ParamBuilder(
        add(std::move(info), [f, sub](void* p, const Value& v) { static_cast<P*>(p)->*f = sub.bind(v); }));
  }
  ParamBuilder numbers(const std::string& key, std::vector<double> P::*f, const std::string& unit,
                       const std::string& help) {
    return bind_scalar(key, ParamKind::number_list, unit, help, [f](void* p, const Value& v) {
      auto& out = static_cast<P*>(p)->*f;
      out.clear();
      for (const auto& it : v.items()) {
        double d = 0;
        it.parse_double(d);
        out.push_back(d);
      }
    });
  }
  ParamBuilder strings(const std::string& key, std::vector<std::string> P::*f, const std::string& help) {
    return bind_scalar(key, ParamKind::string_list, "", help, [f](void* p, const Value& v) {
      auto& out = static_cast<P*>(p)->*f;
      out.clear();
      for (const auto& it : v.items()) out.push_back(it.text());
    });
  }
  /// A nested plugin section of `role`; the plugin creates it with Context::create.
  ParamBuilder section(const std::string& key, Value P::*f, const std::string& role, const std::string& help) {
    ParamInfo info{key, ParamKind::section, "", help};
    info.role = role;
    return ParamBuilder(add(std::move(info), [f](void* p, const Value& v) { static_cast<P*>(p)->*f = v; }));
  }
  ParamBuilder sections(const std::string& key, std::vector<Value> P::*f, const std::string& role,
                        const std::string& help) {
    ParamInfo info{key, ParamKind::section_list, "", help};
    info.role = role;
    return ParamBuilder(add(std::move(info), [f](void* p, const Value& v) { static_cast<P*>(p)->*f = v.items(); }));
  }
  /// Cross-parameter rule, e.g. `soc_low_pct < soc_high_pct`.
  void rule(std::function<void(const P&, SpecChecker&)> fn) {
    checks_.push_back([fn](const void* p, SpecChecker& out) { fn(*static_cast<const P*>(p), out); });
  }
  P bind(const Value& resolved) const {
    P p{};
    apply(&p, resolved);
    return p;
  }

 private:
  static Binder text_binder(std::string P::*f) {
    return [f](void* p, const Value& v) { static_cast<P*>(p)->*f = v.text(); };
  }
  ParamBuilder bind_scalar(const std::string& key, ParamKind kind, const std::string& unit, const std::string& help,
                           Binder b) {
    return ParamBuilder(add(ParamInfo{key, kind, unit, help}, std::move(b)));
  }
};

/// Spec for plugins without parameters.
struct NoParams {};

}  // namespace hevsim
HEVSIM_SDK_API_END
