#include "vvt/lti/interconnect.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "matrix_helpers.hpp"
#include "vvt/error.hpp"

namespace vvt::lti {

namespace {

std::string domain_name(const StateSpace& s) {
  return s.is_discrete() ? "discrete (ts = " + std::to_string(s.ts) + " s)" : "continuous";
}

void require_same_domain(const StateSpace& x, const StateSpace& y, const char* what) {
  const bool same =
      x.is_discrete() == y.is_discrete() && std::abs(x.ts - y.ts) <= 1e-9 * std::max(x.ts, y.ts);
  if (!same) {
    throw InvalidArgument(std::string(what) + ": operands must share the domain and period, got " +
                          domain_name(x) + " and " + domain_name(y));
  }
}

std::string dims(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

}  // namespace

StateSpace series(const StateSpace& first, const StateSpace& second) {
  validate(first);
  validate(second);
  require_same_domain(first, second, "series");
  if (second.inputs() != first.outputs()) {
    throw InvalidArgument("series: second system has " + std::to_string(second.inputs()) +
                          " inputs but the first has " + std::to_string(first.outputs()) +
                          " outputs");
  }
  const Eigen::Index n1 = first.order();
  const Eigen::Index n2 = second.order();
  StateSpace s;
  s.ts = first.ts;
  // x = [x1; x2]:  x1' = A1 x1 + B1 u,  x2' = A2 x2 + B2 (C1 x1 + D1 u),  y = C2 x2 + D2 (C1 x1 +
  // D1 u).
  s.a = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  s.a.topLeftCorner(n1, n1) = first.a;
  s.a.bottomLeftCorner(n2, n1) = second.b * first.c;
  s.a.bottomRightCorner(n2, n2) = second.a;
  s.b.resize(n1 + n2, first.inputs());
  s.b << first.b, second.b * first.d;
  s.c.resize(second.outputs(), n1 + n2);
  s.c << second.d * first.c, second.c;
  s.d = second.d * first.d;
  validate(s);
  return s;
}

StateSpace parallel(const StateSpace& g1, const StateSpace& g2) {
  validate(g1);
  validate(g2);
  require_same_domain(g1, g2, "parallel");
  if (g1.inputs() != g2.inputs() || g1.outputs() != g2.outputs()) {
    throw InvalidArgument("parallel: systems must have the same input/output sizes, got " +
                          dims(g1.outputs(), g1.inputs()) + " and " +
                          dims(g2.outputs(), g2.inputs()));
  }
  const Eigen::Index n1 = g1.order();
  const Eigen::Index n2 = g2.order();
  StateSpace s;
  s.ts = g1.ts;
  s.a = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  s.a.topLeftCorner(n1, n1) = g1.a;
  s.a.bottomRightCorner(n2, n2) = g2.a;
  s.b.resize(n1 + n2, g1.inputs());
  s.b << g1.b, g2.b;
  s.c.resize(g1.outputs(), n1 + n2);
  s.c << g1.c, g2.c;
  s.d = g1.d + g2.d;
  validate(s);
  return s;
}

StateSpace feedback(const StateSpace& g, const StateSpace& k, int sign) {
  validate(g);
  validate(k);
  require_same_domain(g, k, "feedback");
  if (sign != 1 && sign != -1)
    throw InvalidArgument("feedback: sign must be +1 or -1, got " + std::to_string(sign));
  if (k.inputs() != g.outputs() || k.outputs() != g.inputs()) {
    throw InvalidArgument("feedback: controller must be " + dims(g.inputs(), g.outputs()) +
                          " (inputs x outputs swapped from the plant), got " +
                          dims(k.outputs(), k.inputs()));
  }
  const double s = sign;
  const Eigen::Index ng = g.order();
  const Eigen::Index nk = k.order();
  const Eigen::Index ny = g.outputs();
  const Eigen::Index nu = g.inputs();
  // y = Cg xg + Dg u,  u = r + s (Ck xk + Dk y)  =>  (I - s Dg Dk) y = Cg xg + s Dg Ck xk + Dg r.
  const Eigen::MatrixXd loop = Eigen::MatrixXd::Identity(ny, ny) - s * g.d * k.d;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(loop);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-12)) {
    throw NumericalError(
        "feedback: the loop is not well posed: I - sign*Dg*Dk is singular (reciprocal condition " +
        std::to_string(rcond) +
        "), so the algebraic loop through the feedthroughs has no solution");
  }
  Eigen::MatrixXd cy_raw(ny, ng + nk);
  cy_raw << g.c, s * g.d * k.c;
  const Eigen::MatrixXd cy = detail::lu_solve(lu, cy_raw);  // y = cy x + dy r
  const Eigen::MatrixXd dy = lu.solve(g.d);
  Eigen::MatrixXd cu(nu, ng + nk);  // u = cu x + du r
  cu << Eigen::MatrixXd::Zero(nu, ng), s * k.c;
  cu += s * k.d * cy;
  const Eigen::MatrixXd du = Eigen::MatrixXd::Identity(nu, nu) + s * k.d * dy;

  StateSpace cl;
  cl.ts = g.ts;
  cl.a = Eigen::MatrixXd::Zero(ng + nk, ng + nk);
  cl.a.topLeftCorner(ng, ng) = g.a;
  cl.a.bottomRightCorner(nk, nk) = k.a;
  cl.a.topRows(ng) += g.b * cu;
  cl.a.bottomRows(nk) += k.b * cy;
  cl.b.resize(ng + nk, nu);
  cl.b << g.b * du, k.b * dy;
  cl.c = cy;
  cl.d = dy;
  validate(cl);
  return cl;
}

StateSpace unity_feedback_loop(const StateSpace& k, const StateSpace& g) {
  validate(k);
  validate(g);
  require_same_domain(k, g, "unity_feedback_loop");
  if (g.outputs() != k.inputs()) {
    throw InvalidArgument("unity_feedback_loop: controller has " + std::to_string(k.inputs()) +
                          " inputs but the plant has " + std::to_string(g.outputs()) + " outputs");
  }
  const StateSpace forward = series(k, g);
  return feedback(forward, static_gain(Eigen::MatrixXd::Identity(g.outputs(), g.outputs()), g.ts),
                  -1);
}

}  // namespace vvt::lti
