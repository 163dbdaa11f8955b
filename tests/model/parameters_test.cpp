#include "model/parameters.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fivebar::model {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Parameters, DefaultsAreTableIOfThePaper) {
  const Parameters p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_DOUBLE_EQ(p.links[0].mass, 0.1950);
  EXPECT_DOUBLE_EQ(p.links[1].com, 0.3367);
  EXPECT_DOUBLE_EQ(p.links[2].inertia, 8.626e-3);
  EXPECT_DOUBLE_EQ(p.links[3].length, 0.4600);
  EXPECT_DOUBLE_EQ(p.base_distance, 0.424);
  EXPECT_DOUBLE_EQ(p.gravity, 9.81);
}

struct BadField {
  std::string expected;                 // substring of the error message
  std::function<void(Parameters&)> spoil;
  /// Keeps the test name that ctest shows short and readable.
  friend void PrintTo(const BadField& b, std::ostream* os) { *os << '"' << b.expected << '"'; }
};

class ParametersRejects : public ::testing::TestWithParam<BadField> {};

TEST_P(ParametersRejects, NamesTheFieldAndTheCondition) {
  Parameters p;
  GetParam().spoil(p);
  EXPECT_THAT([&] { p.validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(GetParam().expected)));
}

const double kNan = std::numeric_limits<double>::quiet_NaN();

INSTANTIATE_TEST_SUITE_P(
    EachField, ParametersRejects,
    ::testing::Values(
        BadField{"links[0].mass = -1: must be finite and > 0", [](Parameters& p) { p.links[0].mass = -1; }},
        BadField{"links[3].mass = 0", [](Parameters& p) { p.links[3].mass = 0; }},
        BadField{"links[1].length", [](Parameters& p) { p.links[1].length = 0; }},
        BadField{"links[2].inertia", [](Parameters& p) { p.links[2].inertia = -1e-3; }},
        BadField{"links[2].com = 0.5: must be within [0, length]", [](Parameters& p) { p.links[2].com = 0.5; }},
        BadField{"links[0].com = -0.1", [](Parameters& p) { p.links[0].com = -0.1; }},
        BadField{"links[1].mass = nan", [](Parameters& p) { p.links[1].mass = kNan; }},
        BadField{"base_distance", [](Parameters& p) { p.base_distance = 0; }},
        BadField{"gravity = -9.81", [](Parameters& p) { p.gravity = -9.81; }},
        BadField{"singularity_threshold = 0: must be in (0, 1)",
                 [](Parameters& p) { p.singularity_threshold = 0; }}));

TEST(Parameters, AcceptsComAtEitherEndOfTheLink) {
  Parameters p;
  p.links[0].com = 0.0;
  p.links[1].com = p.links[1].length;
  EXPECT_NO_THROW(p.validate());
}

}  // namespace
}  // namespace fivebar::model
