#pragma once
// Prometheus metrics: requests by route and status, request latency histogram, jobs by kind and
// outcome, job duration histograms, gauges (database and log size, checkpoints, jobs in flight,
// imports in progress).

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "storage_figures.hpp"

namespace vvt::server {

class Histogram {
 public:
  static constexpr std::array<double, 14> kBounds = {
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 10.0, 60.0};
  void observe(double seconds);
  // Appends the _bucket/_sum/_count lines; labels without braces, e.g. kind="identify".
  void render(std::string& out, const std::string& name, const std::string& labels) const;

 private:
  std::array<std::uint64_t, kBounds.size()> buckets_{};  // non-cumulative
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
};

class Metrics {
 public:
  // `route` is a route pattern or one of the fixed labels ("static", "unmatched"); `method` is
  // folded by method_label().
  void record_request(const std::string& route, const std::string& method, int status,
                      double seconds);
  void record_job(const std::string& kind, const std::string& outcome, double seconds);

  std::atomic<int> imports_in_progress{0};

  // The exposition text; the caller supplies the gauges it knows.
  std::string render(const StorageFigures& storage, int jobs_queued, int jobs_running) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  Histogram request_latency_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> jobs_;
  std::map<std::string, Histogram> job_durations_;
};

// The method label of a request: one of the HTTP methods the API uses, otherwise "other", so
// that a client sending arbitrary method tokens cannot grow /metrics without bound.
std::string method_label(const std::string& method);

// Escapes a Prometheus label value (backslash, quote, newline).
std::string escape_label(const std::string& value);

}  // namespace vvt::server
