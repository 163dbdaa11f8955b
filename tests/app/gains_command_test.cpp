#include "app/gains_command.hpp"

#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fivebar::app {
namespace {

TEST(GainsCommand, JsonCarriesEveryQuantityOfTheDesign) {
  controller::WorkspaceBox box;
  box.grid = 5;
  box.directions = 8;
  const controller::GainDesign d = controller::design_gains(model::Parameters{}, controller::OutputFeedbackGains{}, box);
  const nlohmann::json j = gain_design_to_json(d);
  for (const char* key : {"L", "a", "b", "c1", "d1", "d2", "A", "A_eigenvalues", "A_hurwitz", "P", "lyapunov_residual",
                          "P_positive_definite", "P_norm", "k_phi_estimate", "k_phi_sampling", "L_star",
                          "L_exceeds_L_star", "velocity_bound_implied"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["k_phi_sampling"]["samples"].get<int>(), d.k_phi_samples);
  EXPECT_DOUBLE_EQ(j["L_star"].get<double>(), 9.0);  // c1 d1^2 with c1 = 1, d1 = 3
  std::ostringstream os;
  print_gain_table(os, d);
  EXPECT_THAT(os.str(), ::testing::HasSubstr("an estimate, not a bound"));
}

}  // namespace
}  // namespace fivebar::app
