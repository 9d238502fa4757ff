#pragma once
// The experiment CSV of design.md §3:
//   # key: value            (optional metadata lines before the header)
//   t,r,u,y[,y_t]            header
//   one row per control tick; y only on rows where a new cam measurement arrived, empty otherwise;
//   y_t (optional) the exact measurement time in s when measurements are off the tick grid.

#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>

#include "vvt/ident/multirate_record.hpp"

namespace vvt::api {

// Raised for malformed CSV; the message names the line (1-based, counting every line of the file)
// and the field.
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ExperimentMetadata {
  std::optional<double> input_period_s;
  std::optional<double> kp;
  std::optional<double> rpm;
  std::optional<double> oil_psi;
  std::optional<double> oil_temp_c;
  std::optional<std::string> bench;
  std::map<std::string, std::string> other;  // any further "# key: value" lines, kept verbatim
};

struct ExperimentCsv {
  ExperimentMetadata metadata;
  ident::MultirateRecord record;  // input_period_s from metadata, else from the t column
  Eigen::VectorXd t;              // the t column as written
};

// Parses and validates. Throws CsvError (syntax, missing columns, non-numeric or non-finite values,
// time not increasing, inconsistent tick spacing) with line and field named.
ExperimentCsv read_experiment_csv(std::istream& in);
ExperimentCsv read_experiment_csv_file(const std::string& path);

// Writes the CSV. y_t is written when write_measurement_times is true (measurements off the grid):
// each measurement lands on the row of the tick at or before its time.
void write_experiment_csv(std::ostream& out, const ExperimentMetadata& metadata,
                          const ident::MultirateRecord& record, bool write_measurement_times);

// True if every measurement time lies on the tick grid (within 1e-9 s).
bool measurements_on_grid(const ident::MultirateRecord& record);

}  // namespace vvt::api
