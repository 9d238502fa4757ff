// algorithms.md §4.1 / §8 item 5: the closed-loop -> open-loop conversion recovers the plant.
#include <gtest/gtest.h>

#include "ident_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/closed_loop_conversion.hpp"

namespace vvt::ident {
namespace {

using vvt::testing::closed_loop;
using vvt::testing::markov;
using vvt::testing::paper_plant_5ms;
using vvt::testing::response;

TEST(ClosedLoopConversion, RecoversThePlantExactly) {
  for (const char* name : {"G_nominal_eq25", "G1500_4", "G1000_2"}) {
    const lti::StateSpace g = paper_plant_5ms(name);
    for (double k : {0.02, 0.1}) {
      const lti::StateSpace h = closed_loop(g, k);
      const lti::StateSpace back = open_loop_from_closed_loop(h, k, /*strictly_proper=*/false);
      // Same Markov parameters (hence the same transfer function) to 1e-9 relative.
      const Eigen::VectorXd hg = markov(g, 400), hb = markov(back, 400);
      EXPECT_LT((hg - hb).cwiseAbs().maxCoeff(), 1e-9 * hg.cwiseAbs().maxCoeff()) << name;
      for (double f : {0.1, 1.0, 5.0, 12.0}) {
        const double w = 2.0 * M_PI * f;
        EXPECT_LT(std::abs(response(back, w) - response(g, w)) / std::abs(response(g, w)), 1e-9);
      }
      // Poles of G: A_h + B_h (1 - D_h)^-1 C_h has the plant's eigenvalues.
      Eigen::VectorXd pg = g.a.eigenvalues().cwiseAbs(), pb = back.a.eigenvalues().cwiseAbs();
      std::sort(pg.data(), pg.data() + pg.size());
      std::sort(pb.data(), pb.data() + pb.size());
      EXPECT_LT((pg - pb).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(ClosedLoopConversion, RejectsBadGain) {
  const lti::StateSpace h = closed_loop(paper_plant_5ms(), 0.1);
  EXPECT_THROW(open_loop_from_closed_loop(h, 0.0), InvalidArgument);
  lti::StateSpace unit = h;
  unit.d(0, 0) = 1.0;
  EXPECT_THROW(open_loop_from_closed_loop(unit, 0.1, false), NumericalError);
}

}  // namespace
}  // namespace vvt::ident
