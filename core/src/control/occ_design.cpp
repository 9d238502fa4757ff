#include "vvt/control/occ_design.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/name_table.hpp"

namespace vvt::control {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr std::pair<OccVariant, std::string_view> kVariantNames[] = {
    {OccVariant::single, "single"},
    {OccVariant::integrator, "integrator"},
    {OccVariant::dual_input, "dual_input"}};

// Implemented controller of the integrator structures: e -> K(s) -> [u1; u2] (error form) ->
// u = u1 + integral(u2); for `integrator` there is no u1 (K has one output, u = integral(K e)).
lti::StateSpace with_output_integrator(const lti::StateSpace& k, bool has_direct) {
  const Eigen::Index n = k.order();
  lti::StateSpace out;
  out.ts = k.ts;
  out.a = MatrixXd::Zero(n + 1, n + 1);
  out.b = MatrixXd::Zero(n + 1, 1);
  out.c = MatrixXd::Zero(1, n + 1);
  out.d = MatrixXd::Zero(1, 1);
  const Eigen::Index integrated = has_direct ? 1 : 0;
  out.a.topLeftCorner(n, n) = k.a;
  out.b.topRows(n) = k.b;
  out.c(0, n) = 1.0;
  if (k.is_discrete()) {
    // Discrete accumulator u_I(k+1) = u_I(k) + u2(k), as in the discrete design plant.
    out.a(n, n) = 1.0;
    out.a.block(n, 0, 1, n) = k.c.row(integrated);
    out.b(n, 0) = k.d(integrated, 0);
  } else {
    out.a.block(n, 0, 1, n) = k.c.row(integrated);
    out.b(n, 0) = k.d(integrated, 0);
  }
  if (has_direct) {
    out.c.leftCols(n) = k.c.row(0);
    out.d(0, 0) = k.d(0, 0);
  }
  return out;
}

ControllerKind kind_of(OccVariant v) {
  switch (v) {
    case OccVariant::single:
      return ControllerKind::occ;
    case OccVariant::integrator:
      return ControllerKind::occ_integrator;
    case OccVariant::dual_input:
      return ControllerKind::occ_dual_input;
  }
  return ControllerKind::occ;
}

void fill_poles(DesignInfo& info, const Eigen::VectorXcd& poles) {
  info.closed_loop_poles_re.clear();
  info.closed_loop_poles_im.clear();
  for (const auto& p : poles) {
    info.closed_loop_poles_re.push_back(p.real());
    info.closed_loop_poles_im.push_back(p.imag());
  }
}

}  // namespace

std::string_view to_string(OccVariant variant) {
  return name_of(kVariantNames, variant);
}

OccVariant occ_variant_from_string(std::string_view name) {
  return value_named(kVariantNames, name, "OCC variant");
}

LqgPlant occ_design_plant(const lti::StateSpace& g, OccVariant variant) {
  lti::validate(g);
  if (!g.is_siso())
    throw InvalidArgument("OCC design needs a SISO plant, got " + std::to_string(g.outputs()) +
                          "x" + std::to_string(g.inputs()));
  if (g.order() == 0) throw InvalidArgument("OCC design needs a dynamic plant (order > 0)");
  const Eigen::Index n = g.order();
  LqgPlant p;
  p.ts = g.ts;
  if (variant == OccVariant::single) {
    p.a = g.a;
    p.b = g.b;
    p.cy = g.c;
    p.m = g.c;
    p.dp = g.b;
    p.du = g.d;
    return p;
  }
  // Augmented state [x; u_p]; continuous: u_p' = u2; discrete: u_p(k+1) = u_p(k) + u2(k) (the
  // design input then is the per-sample increment).
  p.a = MatrixXd::Zero(n + 1, n + 1);
  p.a.topLeftCorner(n, n) = g.a;
  p.a.topRightCorner(n, 1) = g.b;
  if (g.is_discrete()) p.a(n, n) = 1.0;
  p.cy = MatrixXd::Zero(1, n + 1);
  p.cy.leftCols(n) = g.c;
  p.cy(0, n) = g.d(0, 0);
  p.m = p.cy;
  if (variant == OccVariant::integrator) {
    p.b = MatrixXd::Zero(n + 1, 1);
    p.b(n, 0) = 1.0;
    p.du = MatrixXd::Zero(1, 1);
  } else {
    p.b = MatrixXd::Zero(n + 1, 2);
    p.b.block(0, 0, n, 1) = g.b;
    p.b(n, 1) = 1.0;
    p.du = MatrixXd::Zero(1, 2);
    p.du(0, 0) = g.d(0, 0);
  }
  p.dp = p.b;
  return p;
}

Controller design_occ_controller(const lti::StateSpace& plant, const OccDesignSpec& spec) {
  if (spec.ybar.has_value() == spec.q.has_value()) {
    throw InvalidArgument(
        "OCC design needs exactly one of Ybar (variance bound) or Q (fixed weight)");
  }
  if (!(spec.wp > 0.0) || !std::isfinite(spec.wp))
    throw InvalidArgument("OCC design: Wp must be positive");
  if (!(spec.v > 0.0) || !std::isfinite(spec.v))
    throw InvalidArgument("OCC design: V must be positive");
  validate(spec.limits);
  const bool dual = spec.variant == OccVariant::dual_input;
  VectorXd r = spec.r;
  if (r.size() == 0) r = dual ? VectorXd(Eigen::Vector2d(1.0, 20.0)) : VectorXd::Ones(1);
  if (r.size() != (dual ? 2 : 1)) {
    throw InvalidArgument(std::string("OCC design: variant ") +
                          std::string(to_string(spec.variant)) + " needs " +
                          (dual ? "2 control weights (r1,r2)" : "1 control weight") + ", got " +
                          std::to_string(r.size()));
  }
  if (!(r.array() > 0.0).all() || !r.allFinite())
    throw InvalidArgument("OCC design: control weights must be positive");

  const LqgPlant p = occ_design_plant(plant, spec.variant);
  LqgWeights w;
  w.r = r.asDiagonal();
  w.wp = spec.wp * MatrixXd::Identity(p.dp.cols(), p.dp.cols());
  w.v = MatrixXd::Constant(1, 1, spec.v);

  Controller c;
  c.kind = kind_of(spec.variant);
  c.limits = spec.limits;
  DesignInfo& info = c.design;
  info.variant = std::string(to_string(spec.variant));
  info.domain = plant.is_discrete() ? "discrete" : "continuous";
  info.alpha = spec.options.alpha;
  info.r = w.r;
  info.wp = w.wp;
  info.v = w.v;
  LqgDesign d;
  if (spec.q.has_value()) {
    if (!(*spec.q >= 0.0) || !std::isfinite(*spec.q))
      throw InvalidArgument("OCC design: Q must be >= 0");
    w.q = MatrixXd::Constant(1, 1, *spec.q);
    d = design_lqg(p, w);
    info.method = DesignMethod::fixed_q;
    info.verdict = DesignVerdict::fixed_q;
    info.q = VectorXd::Constant(1, *spec.q);
    info.iterations.push_back({info.q, d.y, d.u});
  } else {
    const OccResult occ = design_occ(p, w, VectorXd::Constant(1, *spec.ybar), spec.options);
    d = occ.lqg;
    info.method = occ.method;
    info.update = spec.options.update;
    info.verdict = occ.verdict;
    info.q = occ.q;
    info.ybar = VectorXd::Constant(1, *spec.ybar);
    info.iterations = occ.iterations;
  }
  info.y = d.y;
  info.u = d.u;
  info.cost = d.cost;
  info.diagnostics = d.diagnostics();
  fill_poles(info, d.closed_loop_poles);

  const lti::StateSpace k = d.error_form_controller();
  const lti::StateSpace implemented =
      spec.variant == OccVariant::single ? k : with_output_integrator(k, dual);
  if (implemented.is_discrete()) {
    c.discrete = controller_at_period(implemented, spec.bench_ts);
    // The continuous equivalent is for analysis and display only; a discrete design without one
    // (a controller pole at z = -1) stays valid, and the design record says why it has none.
    try {
      c.continuous = lti::d2c(implemented, lti::Discretization::tustin);
    } catch (const NumericalError& e) {
      info.continuous_absent_reason = std::string("no continuous (Tustin) equivalent: ") + e.what();
    }
  } else {
    c.continuous = implemented;
    c.discrete = controller_at_period(implemented, spec.bench_ts);
  }
  return c;
}

}  // namespace vvt::control
