// Acceptance: the three OCC designs of the paper (algorithms.md §5.5, §10) reproduce
// paper-numbers.json "occ_reproduction" within the stated tolerances, with the constraint active.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "reference_data.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using vvt::control::Controller;
using vvt::control::design_occ_controller;
using vvt::control::OccDesignSpec;
using vvt::control::OccVariant;

const nlohmann::json& occ(const std::string& name) {
  return vvt::testing::paper_numbers().at("occ_reproduction").at(name);
}

// Monic transfer function of a continuous controller, both polynomials scaled by den(0).
vvt::lti::TransferFunction tf_of(const Controller& c) {
  return vvt::lti::normalized(vvt::lti::to_transfer_function(c.continuous.value()));
}

// Compares coefficient vectors relative to each expected coefficient; the expected numerator may
// be shorter (leading zeros of the computed one must then be negligible).
void expect_coefficients(const VectorXd& got, const VectorXd& expected, double tol,
                         const std::string& what) {
  ASSERT_GE(got.size(), expected.size()) << what;
  const Eigen::Index offset = got.size() - expected.size();
  for (Eigen::Index i = 0; i < offset; ++i)
    EXPECT_LT(std::abs(got(i)), 1e-6 * expected.cwiseAbs().maxCoeff()) << what;
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    if (expected(i) == 0.0) {
      EXPECT_LT(std::abs(got(offset + i)), 1e-6 * expected.cwiseAbs().maxCoeff())
          << what << "[" << i << "]";
    } else {
      EXPECT_NEAR(got(offset + i) / expected(i), 1.0, tol)
          << what << "[" << i << "] got " << got(offset + i) << " expected " << expected(i);
    }
  }
}

OccDesignSpec spec_for(OccVariant variant, double ybar, VectorXd r) {
  OccDesignSpec s;
  s.variant = variant;
  s.ybar = ybar;
  s.r = std::move(r);
  return s;
}

TEST(PaperReproduction, Eq29SingleInput) {
  const auto& ref = occ("eq29_single_input");
  const double ybar = ref.at("Ybar").get<double>();
  const Controller c = design_occ_controller(vvt::testing::paper_eq27_plant(),
                                             spec_for(OccVariant::single, ybar, VectorXd::Ones(1)));
  EXPECT_LT(std::abs(c.design.y(0, 0) / ybar - 1.0), 1e-6);
  const double tol = ref.at("tolerance_rel").get<double>();
  EXPECT_NEAR(c.design.q(0) / ref.at("expected_Q").get<double>(), 1.0, tol);
  EXPECT_NEAR(c.design.cost / ref.at("control_cost_trRU").get<double>(), 1.0, tol);
  const auto tf = tf_of(c);
  expect_coefficients(tf.num, vvt::testing::to_vector(ref.at("expected").at("num")), tol,
                      "eq29 num");
  expect_coefficients(tf.den, vvt::testing::to_vector(ref.at("expected").at("den")), tol,
                      "eq29 den");
  EXPECT_EQ(c.design.verdict, vvt::control::DesignVerdict::converged);
  // The paper's printed controller agrees within 0.5 % (algorithms.md §5.5).
  const auto printed = vvt::testing::paper_controller("OCC_eq29");
  expect_coefficients(tf.num, printed.num, 5e-3, "eq29 vs printed num");
  expect_coefficients(tf.den, printed.den, 5e-3, "eq29 vs printed den");
  std::cout << "eq29: q = " << c.design.q(0) << ", iterations " << c.design.iterations.size()
            << ", num " << tf.num.transpose() << ", den " << tf.den.transpose() << "\n";
}

TEST(PaperReproduction, Eq30IntegratorInSeries) {
  const auto& ref = occ("eq30_integrator_in_series");
  const double ybar = ref.at("Ybar").get<double>();
  const Controller c = design_occ_controller(
      vvt::testing::paper_eq27_plant(), spec_for(OccVariant::integrator, ybar, VectorXd::Ones(1)));
  EXPECT_LT(std::abs(c.design.y(0, 0) / ybar - 1.0), 1e-6);
  const double tol = ref.at("tolerance_rel").get<double>();
  EXPECT_NEAR(c.design.q(0) / ref.at("expected_Q").get<double>(), 1.0, tol);
  const auto tf = tf_of(c);
  expect_coefficients(tf.num, vvt::testing::to_vector(ref.at("expected_error_form").at("num")), tol,
                      "eq30 num");
  expect_coefficients(tf.den, vvt::testing::to_vector(ref.at("expected_error_form").at("den")), tol,
                      "eq30 den");
  std::cout << "eq30: q = " << c.design.q(0) << ", iterations " << c.design.iterations.size()
            << ", num " << tf.num.transpose() << ", den " << tf.den.transpose() << "\n";
}

TEST(PaperReproduction, Eq31DualInput) {
  const auto& ref = occ("eq31_dual_input");
  const double ybar = ref.at("Ybar").get<double>();
  const Controller c =
      design_occ_controller(vvt::testing::paper_eq27_plant(),
                            spec_for(OccVariant::dual_input, ybar, Eigen::Vector2d(1.0, 20.0)));
  EXPECT_LT(std::abs(c.design.y(0, 0) / ybar - 1.0), 1e-6);
  const double tol = ref.at("tolerance_rel").get<double>();
  EXPECT_NEAR(c.design.q(0) / ref.at("expected_Q").get<double>(), 1.0, tol);
  const auto tf = tf_of(c);
  const auto& e = ref.at("expected_combined_K1_plus_K2_over_s");
  expect_coefficients(tf.num, vvt::testing::to_vector(e.at("num")), tol, "eq31 num");
  expect_coefficients(tf.den, vvt::testing::to_vector(e.at("den")), tol, "eq31 den");
  std::cout << "eq31: q = " << c.design.q(0) << ", iterations " << c.design.iterations.size()
            << ", num " << tf.num.transpose() << ", den " << tf.den.transpose() << "\n";
}

}  // namespace
