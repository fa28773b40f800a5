#include "plugin_fixture.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace hevsim;

TEST_CASE("placeholder builds", "[harness]") { REQUIRE(test::registry().find("cycle.csv") != nullptr); }
