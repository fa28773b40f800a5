#include "kernel/yaml_io.hpp"

#include <catch2/catch.hpp>

using namespace hevsim;

TEST_CASE("scalars parse strictly", "[value]") {
  double d = 0;
  std::int64_t i = 0;
  bool b = false;
  CHECK(Value::scalar("1.5", {}).parse_double(d));
  CHECK(d == 1.5);
  CHECK_FALSE(Value::scalar("010", {}).parse_int(i));
  CHECK_FALSE(Value::scalar("010", {}).parse_double(d));
  CHECK_FALSE(Value::scalar("yes", {}).parse_bool(b));
  CHECK(Value::scalar("true", {}).parse_bool(b));
}
