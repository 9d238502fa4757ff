// ExperimentRepository's behaviour on both backends: imports with their samples (bytea chunks
// on PostgreSQL, BLOBs on SQLite), filters, pages, removal.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "repository_set.hpp"
#include "sample_chunks.hpp"

namespace vvt::server {
namespace {

// A record of n ticks and m measurements with values that round-trip only when stored bit for
// bit (not through decimal text).
api::ExperimentCsv experiment_csv(Eigen::Index n, Eigen::Index m, std::optional<double> rpm) {
  api::ExperimentCsv csv;
  csv.record.input_period_s = 0.005;
  csv.record.r.resize(n);
  csv.record.u.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    csv.record.r(k) = std::sin(0.1 * static_cast<double>(k)) / 3.0;
    csv.record.u(k) = std::nextafter(static_cast<double>(k), 1e9);
  }
  csv.record.y_time.resize(m);
  csv.record.y.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    csv.record.y_time(k) = 0.0025 * static_cast<double>(k) + 1e-13;
    csv.record.y(k) = std::numeric_limits<double>::denorm_min() * static_cast<double>(k + 1);
  }
  csv.metadata.rpm = rpm;
  csv.metadata.kp = 0.1;
  csv.metadata.other["operator"] = "é";
  return csv;
}

bool bit_equal(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), static_cast<size_t>(a.size()) * sizeof(double)) == 0;
}

class ExperimentRepositoryTest : public RepositoryTest {};

TEST_P(ExperimentRepositoryTest, AnImportLoadsBackBitExactAcrossChunkBoundaries) {
  const auto n = 2 * kSamplesPerChunk + 17;
  const auto csv = experiment_csv(n, kSamplesPerChunk + 1, 1500.0);
  const auto id = all().experiments.import("run 1", std::nullopt, csv);
  const auto e = all().experiments.get(id);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, "import");
  EXPECT_EQ(e->status, "complete");
  EXPECT_EQ(e->name, "run 1");
  EXPECT_EQ(e->tick_count, n);
  EXPECT_EQ(e->measurement_count, kSamplesPerChunk + 1);
  EXPECT_EQ(e->rpm, 1500.0);
  EXPECT_EQ(e->kp, 0.1);
  EXPECT_FALSE(e->bench_id);
  EXPECT_TRUE(e->finished_at);
  const auto loaded = all().experiments.load(id);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->record.input_period_s, 0.005);
  EXPECT_TRUE(bit_equal(loaded->record.r, csv.record.r));
  EXPECT_TRUE(bit_equal(loaded->record.u, csv.record.u));
  EXPECT_TRUE(bit_equal(loaded->record.y_time, csv.record.y_time));
  EXPECT_TRUE(bit_equal(loaded->record.y, csv.record.y));
  EXPECT_EQ(loaded->metadata.rpm, 1500.0);
  EXPECT_EQ(loaded->metadata.other.at("operator"), "é");
  EXPECT_FALSE(all().experiments.load(id + 100));
}

TEST_P(ExperimentRepositoryTest, AnImportThatFailsLeavesNothing) {
  auto csv = experiment_csv(10, 5, 1500.0);
  csv.record.input_period_s = -1.0;  // the schema's CHECK (input_period_s > 0)
  EXPECT_ANY_THROW(all().experiments.import("bad", std::nullopt, csv));
  EXPECT_EQ(all().experiments.list({}, 10, 0).total, 0);
  // A bench that does not exist: the foreign key.
  EXPECT_ANY_THROW(all().experiments.import("orphan", 999, experiment_csv(10, 5, 1500.0)));
  EXPECT_EQ(all().experiments.list({}, 10, 0).total, 0);
}

TEST_P(ExperimentRepositoryTest, FiltersCombineAndPagesFollowTheId) {
  NewBench b;
  b.name = "cell";
  b.agent_token_hash = "h";
  const auto bench = all().benches.create(b);
  ASSERT_TRUE(bench);
  const auto slow = all().experiments.import("slow", bench->id, experiment_csv(8, 4, 1000.0));
  const auto mid = all().experiments.import("mid", std::nullopt, experiment_csv(8, 4, 2000.0));
  const auto fast = all().experiments.import("fast", bench->id, experiment_csv(8, 4, 3000.0));
  all().experiments.import("unknown rpm", std::nullopt, experiment_csv(8, 4, std::nullopt));

  EXPECT_EQ(all().experiments.list({}, 10, 0).total, 4);
  ExperimentFilter on_bench;
  on_bench.bench_id = bench->id;
  const auto page = all().experiments.list(on_bench, 1, 1);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, fast);

  ExperimentFilter band;  // rpm bounds are inclusive; a NULL rpm is outside every band
  band.rpm_min = 2000.0;
  band.rpm_max = 3000.0;
  const auto in_band = all().experiments.list(band, 10, 0);
  ASSERT_EQ(in_band.total, 2);
  EXPECT_EQ(in_band.items[0].id, mid);
  EXPECT_EQ(in_band.items[1].id, fast);
  band.bench_id = bench->id;
  EXPECT_EQ(all().experiments.list(band, 10, 0).total, 1);

  ExperimentFilter status;
  status.kind = "import";
  status.status = "complete";
  EXPECT_EQ(all().experiments.list(status, 10, 0).total, 4);
  status.status = "running";
  EXPECT_EQ(all().experiments.list(status, 10, 0).total, 0);

  const auto created = all().experiments.get(slow)->created_at;
  ExperimentFilter window;  // created_after inclusive, created_before exclusive
  window.created_after = created.substr(0, 4) + "-01-01T00:00:00Z";
  EXPECT_EQ(all().experiments.list(window, 10, 0).total, 4);
  window.created_before = window.created_after;
  EXPECT_EQ(all().experiments.list(window, 10, 0).total, 0);
  ExperimentFilter future;
  future.created_after = "9999-01-01T00:00:00Z";
  EXPECT_EQ(all().experiments.list(future, 10, 0).total, 0);
}

TEST_P(ExperimentRepositoryTest, AnExperimentAModelCameFromIsInUseAndRemovalTakesTheSamples) {
  const auto used = all().experiments.import("used", std::nullopt, experiment_csv(8, 4, 1000.0));
  const auto spare = all().experiments.import("spare", std::nullopt, experiment_csv(8, 4, 1000.0));
  NewModel m;
  m.name = "identified";
  m.source = "identified";
  m.experiment_id = used;
  m.body = nlohmann::json::object();
  all().models.insert(m);
  EXPECT_EQ(all().experiments.remove(used), ExperimentRepository::Remove::in_use);
  EXPECT_TRUE(all().experiments.load(used));
  EXPECT_EQ(all().experiments.remove(spare), ExperimentRepository::Remove::removed);
  EXPECT_FALSE(all().experiments.exists(spare));
  EXPECT_FALSE(all().experiments.load(spare));
  EXPECT_EQ(all().experiments.remove(spare), ExperimentRepository::Remove::not_found);
}

INSTANTIATE_TEST_SUITE_P(Backends, ExperimentRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
