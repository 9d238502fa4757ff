// Fuzz target: the experiment CSV reader (api/experiment_csv.hpp) that POST /api/v1/experiments
// and the replay driver use. Any input either reads or is refused with CsvError (the server
// also maps DataError and InvalidArgument to 4xx); a file that reads and can be written again
// reads back to the same record (to the 10 digits the writer keeps).
#include <cmath>
#include <sstream>
#include <string>

#include "fuzz_check.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/error.hpp"

namespace {

bool close_enough(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::abs(a(i) - b(i)) > 1e-8 * std::max(1.0, std::abs(a(i)))) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vvt::api::ExperimentCsv csv;
  try {
    std::istringstream in{std::string(vvt::fuzz::as_text(data, size))};
    csv = vvt::api::read_experiment_csv(in);
  } catch (const vvt::api::CsvError&) {
    return 0;
  } catch (const vvt::DataError&) {
    return 0;
  } catch (const vvt::InvalidArgument&) {
    return 0;
  }
  const auto& rec = csv.record;
  VVT_FUZZ_CHECK(rec.u.size() == rec.r.size() && rec.y.size() == rec.y_time.size());
  VVT_FUZZ_CHECK(rec.input_period_s > 0.0 && std::isfinite(rec.input_period_s));
  std::ostringstream out;
  try {
    vvt::api::write_experiment_csv(out, csv.metadata, rec, !vvt::api::measurements_on_grid(rec));
  } catch (const vvt::InvalidArgument&) {
    return 0;  // two measurements within one tick cannot be written on rows
  }
  std::istringstream back_in(out.str());
  vvt::api::ExperimentCsv back;
  try {
    back = vvt::api::read_experiment_csv(back_in);
  } catch (const std::exception& e) {
    vvt::fuzz::fail(("a written CSV does not read back: " + std::string(e.what())).c_str(),
                    __FILE__, __LINE__);
  }
  VVT_FUZZ_CHECK(close_enough(back.record.r, rec.r));
  VVT_FUZZ_CHECK(close_enough(back.record.u, rec.u));
  VVT_FUZZ_CHECK(close_enough(back.record.y, rec.y));
  VVT_FUZZ_CHECK(close_enough(back.record.y_time, rec.y_time));
  return 0;
}
