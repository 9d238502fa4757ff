// The closed-loop validation of a model against an experiment (Figs. 11-12): exact for the true
// plant on noise-free, unquantised data (the model loop is the data's loop), close with the
// sensor's quantisation, clearly worse for a wrong plant, and bad input refused.

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/closed_loop_validation.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/discretize.hpp"

namespace {

using namespace vvt;

// With a lead-in the record starts at its operating point (r(0) = the nominal 14 deg), where the
// validation's model loop starts at rest.
ident::SyntheticExperiment experiment(double quantization, int every_ticks,
                                      double lead_in_s = 0.5) {
  ident::SyntheticExperimentOptions o;
  o.lead_in_s = lead_in_s;
  o.prbs = ident::PrbsSpec{9, 12.0, 1, 1};
  o.quantization_deg = quantization;
  o.output_every_ticks = every_ticks;
  o.kp = 0.1;
  return ident::simulate_prbs_experiment(vvt::testing::paper_eq27_plant(), o);
}

TEST(ClosedLoopValidation, TheTruePlantReproducesNoiseFreeDataExactly) {
  for (int every : {1, 4, 5}) {
    const auto e = experiment(0.0, every);
    const auto v = ident::validate_closed_loop(vvt::testing::paper_eq27_plant(), e.record, 0.1);
    EXPECT_LT(v.nrmse, 1e-9) << "every " << every;
    EXPECT_NEAR(v.output_offset, 14.0, 1e-7) << "the loop settles at the nominal 14 deg";
    ASSERT_EQ(v.y_model.size(), e.record.y.size());
    EXPECT_EQ(v.compared, e.record.y.size());
  }
}

TEST(ClosedLoopValidation, ADiscreteModelAtThePeriodGivesTheSameOnGridResult) {
  const auto e = experiment(0.0, 4);
  const auto c = ident::validate_closed_loop(vvt::testing::paper_eq27_plant(), e.record, 0.1);
  const auto d = ident::validate_closed_loop(
      lti::c2d(vvt::testing::paper_eq27_plant(), 0.005, lti::Discretization::zoh), e.record, 0.1);
  EXPECT_LT((c.y_model - d.y_model).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ClosedLoopValidation, QuantisedDataFitsWithinItsResolutionAndAWrongGainDoesNot) {
  // 1 deg sensor resolution: a reading is off by up to 0.5 deg, and the rounding fed back through
  // kp moves the data's loop by less than another 0.5 here, so after the settle the model stays
  // within one resolution of the measurement.
  for (const double lead_in : {0.5, 0.0}) {  // 0: the record starts 12 deg off its operating point
    const auto e = experiment(1.0, 4, lead_in);
    const auto truth =
        ident::validate_closed_loop(vvt::testing::paper_eq27_plant(), e.record, 0.1, 1.0);
    double worst = 0.0;
    for (Eigen::Index j = 0; j < truth.y_time.size(); ++j) {
      if (truth.y_time(j) >= 1.0)
        worst = std::max(worst, std::abs(truth.y_measured(j) - truth.y_model(j)));
    }
    EXPECT_LT(worst, 1.0) << "lead-in " << lead_in;
    // Finer quantisation fits better.
    const auto fine = ident::validate_closed_loop(vvt::testing::paper_eq27_plant(),
                                                  experiment(0.25, 4, lead_in).record, 0.1, 1.0);
    EXPECT_LT(fine.nrmse, truth.nrmse) << "lead-in " << lead_in;
    lti::StateSpace wrong = vvt::testing::paper_eq27_plant();
    wrong.c *= 3.0;  // three times the gain
    const auto bad = ident::validate_closed_loop(wrong, e.record, 0.1, 1.0);
    EXPECT_GT(bad.nrmse, 3.0 * truth.nrmse) << "lead-in " << lead_in;
  }
}

TEST(ClosedLoopValidation, TheReferenceAtRestMakesARecordWithoutLeadInExactFromItsStart) {
  // The inverse PRBS from the first tick: r(0) = 14 +- 12, but the loop rested at the nominal 14.
  const auto e = experiment(0.0, 4, 0.0);
  const auto g = vvt::testing::paper_eq27_plant();
  const auto at_rest = ident::validate_closed_loop(g, e.record, 0.1, 0.0, 14.0);
  EXPECT_LT(at_rest.nrmse, 1e-9);
  EXPECT_NEAR(at_rest.output_offset, 14.0, 1e-7);
  // Starting from r(0) instead leaves a start-up transient in the comparison.
  const auto from_first = ident::validate_closed_loop(g, e.record, 0.1, 0.0);
  EXPECT_GT(from_first.nrmse, 1e-3);
  EXPECT_THROW(ident::validate_closed_loop(g, e.record, 0.1, 0.0, std::nan("")), InvalidArgument);
}

TEST(ClosedLoopValidation, BadInputIsRefused) {
  const auto e = experiment(1.0, 4);
  const auto g = vvt::testing::paper_eq27_plant();
  EXPECT_THROW(ident::validate_closed_loop(g, e.record, std::nan("")), InvalidArgument);
  EXPECT_THROW(ident::validate_closed_loop(g, e.record, 0.1, -1.0), InvalidArgument);
  EXPECT_THROW(ident::validate_closed_loop(g, e.record, 0.1, 1e6), DataError);
  ident::MultirateRecord broken = e.record;
  broken.y(3) = std::nan("");
  EXPECT_THROW(ident::validate_closed_loop(g, broken, 0.1), DataError);
  // A discrete model at another period.
  EXPECT_THROW(
      ident::validate_closed_loop(lti::c2d(g, 0.01, lti::Discretization::zoh), e.record, 0.1),
      InvalidArgument);
}

}  // namespace
