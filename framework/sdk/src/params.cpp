#include <cmath>
#include <hevsim/params.hpp>
#include <sstream>

namespace hevsim {

const char* to_string(ParamKind k) {
  switch (k) {
    case ParamKind::number:
      return "number";
    case ParamKind::integer:
      return "integer";
    case ParamKind::boolean:
      return "boolean";
    case ParamKind::string:
      return "string";
    case ParamKind::choice:
      return "choice";
    case ParamKind::path:
      return "path";
    case ParamKind::number_list:
      return "number list";
    case ParamKind::string_list:
      return "string list";
    case ParamKind::section:
      return "section";
    case ParamKind::section_list:
      return "section list";
    case ParamKind::group:
      return "group";
  }
  return "?";
}

const ParamInfo* ParamSpec::find(const std::string& key) const {
  for (const auto& p : params_)
    if (p.key == key) return &p;
  return nullptr;
}

ParamInfo& ParamSpec::add(ParamInfo info, Binder binder) {
  params_.push_back(std::move(info));
  binders_.push_back(std::move(binder));
  return params_.back();
}

void ParamSpec::apply(void* params, const Value& resolved) const {
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Value* v = resolved.find(params_[i].key);
    if (v && !v->is_null()) binders_[i](params, *v);
  }
}

void ParamSpec::check(const void* params, SpecChecker& out) const {
  for (const auto& c : checks_) c(params, out);
}

ParamBuilder& ParamBuilder::def(double v) {
  p_->has_default = true;
  p_->default_value = Value::scalar(format_exact(v), {});
  return *this;
}
ParamBuilder& ParamBuilder::def(bool v) {
  p_->has_default = true;
  p_->default_value = Value::scalar(v ? "true" : "false", {});
  return *this;
}
ParamBuilder& ParamBuilder::def(const char* v) {
  p_->has_default = true;
  p_->default_value = Value::scalar(v, {}, /*quoted=*/true);
  return *this;
}
ParamBuilder& ParamBuilder::def(const std::vector<double>& v) {
  p_->has_default = true;
  Value seq = Value::sequence({});
  for (double d : v) seq.push_back(Value::scalar(format_exact(d), {}));
  p_->default_value = seq;
  return *this;
}
ParamBuilder& ParamBuilder::def_empty() {
  p_->has_default = true;
  if (p_->kind == ParamKind::section)
    p_->default_value = Value::null({});
  else
    p_->default_value = Value::sequence({});
  return *this;
}

}  // namespace hevsim
