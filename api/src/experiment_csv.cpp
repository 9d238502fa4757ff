#include "vvt/api/experiment_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string_view>
#include <vector>

#include "vvt/error.hpp"

namespace vvt::api {

namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string where(size_t line, const std::string& field) {
  return "line " + std::to_string(line) + ", field '" + field + "'";
}

double parse_finite(const std::string& text, size_t line, const std::string& field) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty()) throw CsvError(where(line, field) + ": value missing");
  if (ec != std::errc() || ptr != end) {
    throw CsvError(where(line, field) + ": '" + text + "' is not a number");
  }
  if (!std::isfinite(v)) throw CsvError(where(line, field) + ": value is not finite");
  return v;
}

// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF): text metadata
// ends up in JSON, which cannot carry anything else.
bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    static constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

void set_metadata(ExperimentMetadata& meta, const std::string& key, const std::string& value,
                  size_t line) {
  if (!valid_utf8(key) || !valid_utf8(value)) {
    throw CsvError(where(line, "#") + ": metadata that is not valid UTF-8");
  }
  auto number = [&] { return parse_finite(value, line, "# " + key); };
  if (key == "input_period_s") {
    meta.input_period_s = number();
    if (*meta.input_period_s <= 0)
      throw CsvError(where(line, "# input_period_s") + ": must be > 0");
  } else if (key == "kp") {
    meta.kp = number();
  } else if (key == "rpm") {
    meta.rpm = number();
  } else if (key == "oil_psi") {
    meta.oil_psi = number();
  } else if (key == "oil_temp_c") {
    meta.oil_temp_c = number();
  } else if (key == "bench") {
    meta.bench = value;
  } else {
    meta.other[key] = value;
  }
}

}  // namespace

ExperimentCsv read_experiment_csv(std::istream& in) {
  ExperimentCsv out;
  std::string raw;
  size_t line_no = 0;
  int col_t = -1, col_r = -1, col_u = -1, col_y = -1, col_yt = -1;
  size_t columns = 0;
  std::vector<double> t, r, u, y_time, y;

  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;  // a plain comment
      set_metadata(out.metadata, trim(std::string_view(line).substr(1, colon - 1)),
                   trim(std::string_view(line).substr(colon + 1)), line_no);
      continue;
    }
    auto fields = split_fields(line);
    if (columns == 0) {  // header
      for (size_t i = 0; i < fields.size(); ++i) {
        const auto& name = fields[i];
        int* slot = name == "t"     ? &col_t
                    : name == "r"   ? &col_r
                    : name == "u"   ? &col_u
                    : name == "y"   ? &col_y
                    : name == "y_t" ? &col_yt
                                    : nullptr;
        if (!slot)
          throw CsvError("line " + std::to_string(line_no) + ": unknown column '" + name + "'");
        if (*slot >= 0)
          throw CsvError("line " + std::to_string(line_no) + ": column '" + name + "' twice");
        *slot = static_cast<int>(i);
      }
      for (auto [col, name] : {std::pair{col_t, "t"}, {col_r, "r"}, {col_u, "u"}, {col_y, "y"}}) {
        if (col < 0)
          throw CsvError("line " + std::to_string(line_no) + ": header lacks column '" + name +
                         "'");
      }
      columns = fields.size();
      continue;
    }
    if (fields.size() != columns) {
      throw CsvError("line " + std::to_string(line_no) + ": expected " + std::to_string(columns) +
                     " fields, got " + std::to_string(fields.size()));
    }
    const double tk = parse_finite(fields[col_t], line_no, "t");
    if (!t.empty() && !(tk > t.back()))
      throw CsvError(where(line_no, "t") + ": time must increase");
    t.push_back(tk);
    r.push_back(parse_finite(fields[col_r], line_no, "r"));
    u.push_back(parse_finite(fields[col_u], line_no, "u"));
    if (!fields[col_y].empty()) {
      double when = tk;
      if (col_yt >= 0 && !fields[col_yt].empty()) {
        when = parse_finite(fields[col_yt], line_no, "y_t");
        if (when < tk - 1e-9)
          throw CsvError(where(line_no, "y_t") + ": measurement time before its row");
      }
      if (!y_time.empty() && !(when > y_time.back())) {
        throw CsvError(where(line_no, "y_t") + ": measurement times must increase");
      }
      y_time.push_back(when);
      y.push_back(parse_finite(fields[col_y], line_no, "y"));
    } else if (col_yt >= 0 && !fields[col_yt].empty()) {
      throw CsvError(where(line_no, "y_t") + ": y_t given without y");
    }
  }
  if (columns == 0) throw CsvError("no header row (expected t,r,u,y)");
  if (t.size() < 2) throw CsvError("too few rows: " + std::to_string(t.size()));

  double period = out.metadata.input_period_s.value_or((t.back() - t.front()) /
                                                       static_cast<double>(t.size() - 1));
  for (size_t k = 0; k < t.size(); ++k) {
    const double expected = t.front() + static_cast<double>(k) * period;
    if (std::abs(t[k] - expected) > 1e-3 * period + 1e-9) {
      throw CsvError("row " + std::to_string(k + 1) + " (t = " + std::to_string(t[k]) +
                     "): rows must be one control tick apart (period " + std::to_string(period) +
                     " s)");
    }
  }
  out.t = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
  auto& rec = out.record;
  rec.input_period_s = period;
  rec.r = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  rec.u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  rec.y = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  rec.y_time =
      Eigen::Map<const Eigen::VectorXd>(y_time.data(), static_cast<Eigen::Index>(y_time.size()));
  rec.y_time.array() -= t.front();
  try {
    ident::validate(rec);
  } catch (const DataError& e) {
    throw CsvError(e.what());
  }
  return out;
}

ExperimentCsv read_experiment_csv_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CsvError("cannot open '" + path + "'");
  return read_experiment_csv(in);
}

bool measurements_on_grid(const ident::MultirateRecord& record) {
  for (Eigen::Index j = 0; j < record.y_time.size(); ++j) {
    const double ticks = record.y_time(j) / record.input_period_s;
    if (std::abs(ticks - std::round(ticks)) * record.input_period_s > 1e-9) return false;
  }
  return true;
}

void write_experiment_csv(std::ostream& out, const ExperimentMetadata& meta,
                          const ident::MultirateRecord& record, bool write_measurement_times) {
  ident::validate(record);
  const auto old_precision = out.precision();
  out << std::setprecision(10);
  out << "# input_period_s: " << record.input_period_s << "\n";
  if (meta.kp) out << "# kp: " << *meta.kp << "\n";
  if (meta.rpm) out << "# rpm: " << *meta.rpm << "\n";
  if (meta.oil_psi) out << "# oil_psi: " << *meta.oil_psi << "\n";
  if (meta.oil_temp_c) out << "# oil_temp_c: " << *meta.oil_temp_c << "\n";
  if (meta.bench) out << "# bench: " << *meta.bench << "\n";
  for (const auto& [key, value] : meta.other) out << "# " << key << ": " << value << "\n";
  out << (write_measurement_times ? "t,r,u,y,y_t\n" : "t,r,u,y\n");
  const double period = record.input_period_s;
  Eigen::Index next = 0;
  for (Eigen::Index k = 0; k < record.r.size(); ++k) {
    const double tk = static_cast<double>(k) * period;
    out << tk << "," << record.r(k) << "," << record.u(k) << ",";
    // A measurement belongs to the row of the tick at or before its time.
    const bool has_y = next < record.y.size() && record.y_time(next) < tk + period - 1e-9 * period;
    if (has_y) {
      out << record.y(next);
      if (write_measurement_times) out << "," << record.y_time(next);
      ++next;
      // More than one measurement per tick cannot be written on one row.
      if (next < record.y.size() && record.y_time(next) < tk + period - 1e-9 * period) {
        throw InvalidArgument("two measurements within one tick at t = " + std::to_string(tk));
      }
    } else if (write_measurement_times) {
      out << ",";
    }
    out << "\n";
  }
  out.precision(old_precision);
}

}  // namespace vvt::api
