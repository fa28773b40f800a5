// Value tree, strict scalars, YAML reading with marks, duplicate keys.
#include <catch2/catch.hpp>

#include "kernel/yaml_io.hpp"

using namespace hevsim;
using hevsim::kernel::parse_yaml_text;

TEST_CASE("numbers parse strictly: decimal only, no octal, no leading zeros", "[value]") {
  double d = 0;
  std::int64_t i = 0;
  CHECK(Value::scalar("1.5", {}).parse_double(d));
  CHECK(d == 1.5);
  CHECK(Value::scalar("-2e3", {}).parse_double(d));
  CHECK(d == -2000.0);
  CHECK(Value::scalar(".5", {}).parse_double(d));
  CHECK(Value::scalar("0.25", {}).parse_double(d));
  CHECK(Value::scalar("0", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("010", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("010", {}).parse_double(d));
  CHECK_FALSE(Value::scalar("0x1A", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("1_000", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("nan", {}).parse_double(d));
  CHECK_FALSE(Value::scalar(".inf", {}).parse_double(d));
  CHECK_FALSE(Value::scalar("1e999", {}).parse_double(d));
  CHECK_FALSE(Value::scalar("1.5", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("12abc", {}).parse_double(d));
  CHECK_FALSE(Value::scalar("", {}).parse_double(d));
  // A quoted "5" is a string, not a number.
  CHECK_FALSE(Value::scalar("5", {}, true).parse_double(d));
}

TEST_CASE("booleans are only true and false", "[value]") {
  bool b = false;
  CHECK(Value::scalar("true", {}).parse_bool(b));
  CHECK(b);
  CHECK(Value::scalar("false", {}).parse_bool(b));
  CHECK_FALSE(b);
  for (const char* w : {"yes", "no", "on", "off", "True", "y", "1"}) CHECK_FALSE(Value::scalar(w, {}).parse_bool(b));
}

TEST_CASE("YAML becomes a value tree with 1-based marks", "[value][yaml]") {
  const Value v = parse_yaml_text("a: 1\nb:\n  c: [x, 'y']\n", "f.yaml");
  REQUIRE(v.is_map());
  const Value::Entry* a = v.find_entry("a");
  REQUIRE(a);
  CHECK(a->key_mark.file == "f.yaml");
  CHECK(a->key_mark.line == 1);
  CHECK(a->key_mark.col == 1);
  CHECK(a->value.mark().col == 4);
  const Value* c = v.find("b")->find("c");
  REQUIRE(c->is_sequence());
  CHECK(c->items()[0].mark().line == 3);
  CHECK(c->items()[0].mark().col == 7);
  CHECK_FALSE(c->items()[0].quoted());
  CHECK(c->items()[1].quoted());
  CHECK(v.keys() == std::vector<std::string>{"a", "b"});
}

TEST_CASE("duplicate keys are rejected with both places", "[value][yaml]") {
  try {
    parse_yaml_text("a: 1\nb: 2\na: 3\n", "dup.yaml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    const std::string s = e.diagnostics()[0].str();
    CHECK(s.find("dup.yaml:3:1: error: a: duplicate key 'a' (first defined at dup.yaml:1:1)") != std::string::npos);
  }
}

TEST_CASE("YAML syntax errors carry the position", "[value][yaml]") {
  try {
    parse_yaml_text("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.diagnostics()[0].mark.file == "bad.yaml");
    CHECK(e.diagnostics()[0].mark.line >= 1);
    CHECK(e.diagnostics()[0].message.find("YAML syntax error") != std::string::npos);
  }
}

TEST_CASE("merge keys and tags are refused", "[value][yaml]") {
  CHECK_THROWS_AS(parse_yaml_text("base: &b {x: 1}\nc:\n  <<: *b\n", "m.yaml"), ConfigError);
  CHECK_THROWS_AS(parse_yaml_text("a: !!str 5\n", "t.yaml"), ConfigError);
}

TEST_CASE("emitted YAML reads back to the same tree", "[value][yaml]") {
  const std::string src =
      "a: 1.5\nname: \"010\"\nflag: true\nlist: [1, 2, 3]\nnested:\n  s: \"yes\"\n  seq:\n    - type: x.y\n      k: "
      "2\n    - type: x.z\n";
  const Value v = parse_yaml_text(src, "r.yaml");
  const Value w = parse_yaml_text(kernel::emit_yaml(v), "r2.yaml");
  CHECK(kernel::emit_yaml(v) == kernel::emit_yaml(w));
  CHECK(w.find("name")->quoted());
  CHECK(w.find("nested")->find("s")->quoted());
  double d = 0;
  CHECK(w.find("a")->parse_double(d));
  CHECK(w.find("nested")->find("seq")->items()[1].find("type")->text() == "x.z");
}

TEST_CASE("did you mean finds near misses only", "[diagnostics]") {
  CHECK(did_you_mean("soc_hihg_pct", {"soc_high_pct", "soc_low_pct"}) == "soc_high_pct");
  CHECK(did_you_mean("strategy.dpp", {"strategy.dp", "strategy.ecms"}) == "strategy.dp");
  CHECK(did_you_mean("zzzzzz", {"mass_kg", "crr"}).empty());
}
