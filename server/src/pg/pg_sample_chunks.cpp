#include "pg/pg_sample_chunks.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

#include "sample_chunks.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgInsertChunk =
    "INSERT INTO sample_chunks(experiment_id, stream, chunk_index, first_sample, sample_count, "
    "data) VALUES ($1, $2, $3, $4, $5, $6)";

void pg_insert_chunk(PgConnection& c, std::int64_t experiment_id, const char* stream,
                     std::int64_t chunk, std::int64_t first, std::int64_t count,
                     const std::vector<std::byte>& bytes) {
  const PgParam params[] = {experiment_id, stream, chunk, first, count, PgParam::bytes(bytes)};
  c.query(kPgInsertChunk, params);
}

void pg_insert_stream(PgConnection& c, std::int64_t experiment_id, const char* stream,
                      std::span<const Eigen::VectorXd* const> columns) {
  const Eigen::Index n = columns.front()->size();
  std::int64_t chunk = 0;
  for (Eigen::Index first = 0; first < n; first += kSamplesPerChunk, ++chunk) {
    const Eigen::Index count = std::min(kSamplesPerChunk, n - first);
    pg_insert_chunk(c, experiment_id, stream, chunk, static_cast<std::int64_t>(first),
                    static_cast<std::int64_t>(count), encode_columns(columns, first, count));
  }
}

void pg_load_stream(PgConnection& c, std::int64_t experiment_id, const char* stream,
                    std::span<Eigen::VectorXd* const> columns) {
  // One statement, so one snapshot: under READ COMMITTED a separate count could miss a chunk an
  // agent appended in between.
  auto chunks = c.query_with(
      "SELECT first_sample, sample_count, data FROM sample_chunks WHERE experiment_id = $1 AND "
      "stream = $2 ORDER BY chunk_index",
      experiment_id, stream);
  Eigen::Index total = 0;
  for (int i = 0; i < chunks.rows(); ++i) total += static_cast<Eigen::Index>(chunks.int64(i, 1));
  for (auto* column : columns) column->resize(total);
  Eigen::Index expected_first = 0;
  for (int i = 0; i < chunks.rows(); ++i) {
    const auto first = static_cast<Eigen::Index>(chunks.int64(i, 0));
    const auto count = static_cast<Eigen::Index>(chunks.int64(i, 1));
    if (first != expected_first || first + count > total) {
      throw std::runtime_error("sample chunks of experiment " + std::to_string(experiment_id) +
                               " are not contiguous");
    }
    decode_columns(chunks.bytes(i, 2), columns, first, count);
    expected_first = first + count;
  }
}

}  // namespace

void pg_insert_samples(PgConnection& c, std::int64_t experiment_id,
                       const ident::MultirateRecord& record) {
  const Eigen::VectorXd* ticks[] = {&record.r, &record.u};
  if (record.r.size() > 0) pg_insert_stream(c, experiment_id, "ticks", ticks);
  const Eigen::VectorXd* measurements[] = {&record.y_time, &record.y};
  if (record.y.size() > 0) pg_insert_stream(c, experiment_id, "measurements", measurements);
}

void pg_load_samples(PgConnection& c, std::int64_t experiment_id, ident::MultirateRecord& record) {
  Eigen::VectorXd* ticks[] = {&record.r, &record.u};
  pg_load_stream(c, experiment_id, "ticks", ticks);
  Eigen::VectorXd* measurements[] = {&record.y_time, &record.y};
  pg_load_stream(c, experiment_id, "measurements", measurements);
}

void pg_append_chunk(PgConnection& c, std::int64_t experiment_id, const char* stream,
                     std::int64_t first, const std::vector<double>& a,
                     const std::vector<double>& b) {
  const auto n = static_cast<Eigen::Index>(a.size());
  const Eigen::VectorXd ca = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
  const Eigen::VectorXd cb = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
  const Eigen::VectorXd* columns[] = {&ca, &cb};
  const auto chunk = c.query_with(
                          "SELECT COALESCE(MAX(chunk_index) + 1, 0) FROM sample_chunks WHERE "
                          "experiment_id = $1 AND stream = $2",
                          experiment_id, stream)
                         .int64(0, 0);
  pg_insert_chunk(c, experiment_id, stream, chunk, first, static_cast<std::int64_t>(n),
                  encode_columns(columns, 0, n));
}

}  // namespace vvt::server::pg
