// StorageStatus on both backends: what /health and /metrics report.

#include <gtest/gtest.h>

#include "migrations.hpp"
#include "pg/pg_migrations.hpp"
#include "repository_set.hpp"

namespace vvt::server {
namespace {

class StorageStatusTest : public RepositoryTest {};

TEST_P(StorageStatusTest, HealthySchemaVersionAndSize) {
  EXPECT_TRUE(all().status.healthy());
  EXPECT_EQ(all().status.schema_version(), embedded_migrations().back().version);
  EXPECT_EQ(all().status.schema_version(), pg::embedded_postgresql_migrations().back().version);
  const auto before = all().status.figures();
  EXPECT_GT(before.database_bytes, 0);
  EXPECT_GE(before.log_bytes, 0);
  api::ExperimentCsv big;
  big.record.r = Eigen::VectorXd::Random(200000);
  big.record.u = Eigen::VectorXd::Random(200000);
  all().experiments.import("big", std::nullopt, big);
  EXPECT_GT(all().status.figures().database_bytes, before.database_bytes)
      << "3.2 MB of samples and the size did not grow";
}

INSTANTIATE_TEST_SUITE_P(Backends, StorageStatusTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
