#include "app/model_command.hpp"

#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "model/errors.hpp"
#include "support/configurations.hpp"

namespace fivebar::app {
namespace {

using ::testing::HasSubstr;

TEST(ModelCommand, ReportAtPaperInitialConfigurationIsOnTheManifold) {
  const model::Parameters p;
  const nlohmann::json r = calc_model_report(p, fivebar::testing::paper_initial(), Vec2::Zero());
  EXPECT_NEAR(r["q_full_deg"][0].get<double>(), 90.0, 1e-12);
  EXPECT_NEAR(r["q_full_deg"][1].get<double>(), 100.0, 1e-12);
  EXPECT_NEAR(r["phi"][0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(r["phi"][1].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(r["serial_mass_matrix"].size(), 4u);
  EXPECT_EQ(r["rho"].size(), 4u);
  EXPECT_EQ(r["rho"][0].size(), 2u);
  // At rest the Coriolis torque vanishes and the energy is pure potential.
  EXPECT_DOUBLE_EQ(r["reduced_coriolis_torque"][0].get<double>(), 0.0);
}

TEST(ModelCommand, TableNamesEveryQuantityWithItsUnit) {
  const model::Parameters p;
  std::ostringstream os;
  print_model_table(os, calc_model_report(p, fivebar::testing::paper_initial(), Vec2(0.5, -0.5)));
  for (const char* label : {"q' = sigma(q) [deg]", "P, end effector [m]", "phi(q') [m]", "singularity margin",
                            "D'(q'), serial inertia [kg m^2]", "g'(q'), serial gravity [N m]", "rho(q)",
                            "D(q), reduced inertia", "g(q), reduced gravity [N m]"}) {
    EXPECT_THAT(os.str(), HasSubstr(label));
  }
}

TEST(ModelCommand, UnassemblableConfigurationThrowsAssemblyError) {
  const model::Parameters p;
  EXPECT_THROW(calc_model_report(p, Vec2(M_PI, 0.0), Vec2::Zero()), model::AssemblyError);
}

}  // namespace
}  // namespace fivebar::app
