#pragma once
// The paper's nominal plant in state space (Eq. 27, `G_nominal_eq27_ss` in paper-numbers.json),
// shared by the design, JSON and benchmark code.

#include <Eigen/Dense>

#include "reference_data.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::testing {

inline lti::StateSpace paper_eq27_plant() {
  const auto& m = paper_numbers().at("models").at("G_nominal_eq27_ss");
  auto mat = [](const nlohmann::json& j) {
    Eigen::MatrixXd out(static_cast<Eigen::Index>(j.size()),
                        static_cast<Eigen::Index>(j.at(0).size()));
    for (Eigen::Index i = 0; i < out.rows(); ++i) {
      for (Eigen::Index k = 0; k < out.cols(); ++k)
        out(i, k) = j.at(static_cast<size_t>(i)).at(static_cast<size_t>(k)).get<double>();
    }
    return out;
  };
  return {mat(m.at("A")), mat(m.at("B")), mat(m.at("C")), mat(m.at("D")), 0.0};
}

}  // namespace vvt::testing
