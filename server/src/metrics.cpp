#include "metrics.hpp"

#include <cstdio>

namespace vvt::server {

namespace {

std::string number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

}  // namespace

std::string escape_label(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void Histogram::observe(double seconds) {
  for (size_t i = 0; i < kBounds.size(); ++i) {
    if (seconds <= kBounds[i]) {
      ++buckets_[i];
      break;
    }
  }
  ++count_;
  sum_ += seconds;
}

void Histogram::render(std::string& out, const std::string& name, const std::string& labels) const {
  const std::string sep = labels.empty() ? "" : ",";
  std::uint64_t cumulative = 0;
  for (size_t i = 0; i < kBounds.size(); ++i) {
    cumulative += buckets_[i];
    out += name + "_bucket{" + labels + sep + "le=\"" + number(kBounds[i]) + "\"} " +
           std::to_string(cumulative) + "\n";
  }
  out += name + "_bucket{" + labels + sep + "le=\"+Inf\"} " + std::to_string(count_) + "\n";
  const std::string braces = labels.empty() ? "" : "{" + labels + "}";
  out += name + "_sum" + braces + " " + number(sum_) + "\n";
  out += name + "_count" + braces + " " + std::to_string(count_) + "\n";
}

std::string method_label(const std::string& method) {
  static const char* const kKnown[] = {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"};
  for (const char* known : kKnown) {
    if (method == known) return method;
  }
  return "other";
}

void Metrics::record_request(const std::string& route, const std::string& method, int status,
                             double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, method_label(method), status}];
  request_latency_.observe(seconds);
}

void Metrics::record_job(const std::string& kind, const std::string& outcome, double seconds) {
  std::lock_guard lock(mutex_);
  ++jobs_[{kind, outcome}];
  job_durations_[kind].observe(seconds);
}

std::string Metrics::render(const StorageFigures& storage, int jobs_queued,
                            int jobs_running) const {
  std::lock_guard lock(mutex_);
  std::string out;
  out += "# HELP vvt_http_requests_total HTTP requests by route template, method and status.\n";
  out += "# TYPE vvt_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    const auto& [route, method, status] = key;
    out += "vvt_http_requests_total{route=\"" + escape_label(route) + "\",method=\"" +
           escape_label(method) + "\",status=\"" + std::to_string(status) + "\"} " +
           std::to_string(count) + "\n";
  }
  out += "# HELP vvt_http_request_duration_seconds Time from request parsed to response built.\n";
  out += "# TYPE vvt_http_request_duration_seconds histogram\n";
  request_latency_.render(out, "vvt_http_request_duration_seconds", "");
  out += "# HELP vvt_jobs_total Finished jobs by kind and outcome.\n";
  out += "# TYPE vvt_jobs_total counter\n";
  for (const auto& [key, count] : jobs_) {
    out += "vvt_jobs_total{kind=\"" + escape_label(key.first) + "\",outcome=\"" +
           escape_label(key.second) + "\"} " + std::to_string(count) + "\n";
  }
  out += "# HELP vvt_job_duration_seconds Run time of finished jobs by kind.\n";
  out += "# TYPE vvt_job_duration_seconds histogram\n";
  for (const auto& [kind, histogram] : job_durations_) {
    histogram.render(out, "vvt_job_duration_seconds", "kind=\"" + escape_label(kind) + "\"");
  }
  out += "# HELP vvt_jobs_queued Jobs waiting for a worker.\n# TYPE vvt_jobs_queued gauge\n";
  out += "vvt_jobs_queued " + std::to_string(jobs_queued) + "\n";
  out += "# HELP vvt_jobs_running Jobs on a worker now.\n# TYPE vvt_jobs_running gauge\n";
  out += "vvt_jobs_running " + std::to_string(jobs_running) + "\n";
  out += "# HELP vvt_imports_in_progress CSV imports being written.\n";
  out += "# TYPE vvt_imports_in_progress gauge\n";
  out += "vvt_imports_in_progress " + std::to_string(imports_in_progress.load()) + "\n";
  out += "# HELP vvt_database_size_bytes SQLite main file plus write-ahead log.\n";
  out += "# TYPE vvt_database_size_bytes gauge\n";
  out += "vvt_database_size_bytes " + std::to_string(storage.database_bytes) + "\n";
  out += "# HELP vvt_database_log_bytes SQLite write-ahead log.\n";
  out += "# TYPE vvt_database_log_bytes gauge\n";
  out += "vvt_database_log_bytes " + std::to_string(storage.log_bytes) + "\n";
  out += "# HELP vvt_database_checkpoints_total Write-ahead log checkpoints by mode.\n";
  out += "# TYPE vvt_database_checkpoints_total counter\n";
  out += "vvt_database_checkpoints_total{mode=\"passive\"} " + std::to_string(storage.checkpoints) +
         "\n";
  out += "vvt_database_checkpoints_total{mode=\"restart\"} " +
         std::to_string(storage.restart_checkpoints) + "\n";
  out +=
      "# HELP vvt_database_checkpoints_incomplete_total Checkpoints that left part of the log.\n";
  out += "# TYPE vvt_database_checkpoints_incomplete_total counter\n";
  out += "vvt_database_checkpoints_incomplete_total " +
         std::to_string(storage.incomplete_checkpoints) + "\n";
  return out;
}

}  // namespace vvt::server
