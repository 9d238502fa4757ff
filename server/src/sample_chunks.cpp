#include "sample_chunks.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vvt::server {

static_assert(std::endian::native == std::endian::little, "sample chunks are little-endian");

std::vector<std::byte> encode_columns(std::span<const Eigen::VectorXd* const> columns,
                                      Eigen::Index first, Eigen::Index count) {
  std::vector<std::byte> out(static_cast<size_t>(count) * columns.size() * sizeof(double));
  std::byte* p = out.data();
  for (Eigen::Index k = first; k < first + count; ++k) {
    for (const auto* column : columns) {
      const double v = (*column)(k);
      std::memcpy(p, &v, sizeof v);
      p += sizeof v;
    }
  }
  return out;
}

void decode_columns(std::span<const std::byte> data, std::span<Eigen::VectorXd* const> columns,
                    Eigen::Index first, Eigen::Index count) {
  const size_t width = columns.size() * sizeof(double);
  if (data.size() != static_cast<size_t>(count) * width) {
    throw std::runtime_error("sample chunk at " + std::to_string(first) + " has " +
                             std::to_string(data.size()) + " bytes, expected " +
                             std::to_string(static_cast<size_t>(count) * width));
  }
  const std::byte* p = data.data();
  for (Eigen::Index k = first; k < first + count; ++k) {
    for (auto* column : columns) {
      double v = 0.0;
      std::memcpy(&v, p, sizeof v);
      p += sizeof v;
      (*column)(k) = v;
    }
  }
}

namespace {

void insert_stream(Database& db, std::int64_t experiment_id, const char* stream,
                   std::span<const Eigen::VectorXd* const> columns) {
  const Eigen::Index n = columns.front()->size();
  auto insert = db.prepare(
      "INSERT INTO sample_chunks(experiment_id, stream, chunk_index, first_sample, sample_count, "
      "data) VALUES (?, ?, ?, ?, ?, ?)");
  std::int64_t chunk = 0;
  for (Eigen::Index first = 0; first < n; first += kSamplesPerChunk, ++chunk) {
    const Eigen::Index count = std::min(kSamplesPerChunk, n - first);
    const auto bytes = encode_columns(columns, first, count);
    insert->bind(1, experiment_id)
        .bind(2, stream)
        .bind(3, chunk)
        .bind(4, static_cast<std::int64_t>(first))
        .bind(5, static_cast<std::int64_t>(count))
        .bind_blob(6, bytes);
    insert->run();
    insert->reset();
  }
}

void load_stream(Database& db, std::int64_t experiment_id, const char* stream,
                 std::span<Eigen::VectorXd* const> columns) {
  auto count_query = db.prepare(
      "SELECT COALESCE(SUM(sample_count), 0) FROM sample_chunks WHERE experiment_id = ? AND "
      "stream = ?");
  count_query->bind(1, experiment_id).bind(2, stream);
  count_query->step();
  const auto total = static_cast<Eigen::Index>(count_query->int64(0));
  for (auto* column : columns) column->resize(total);
  auto chunks = db.prepare(
      "SELECT first_sample, sample_count, data FROM sample_chunks WHERE experiment_id = ? AND "
      "stream = ? ORDER BY chunk_index");
  chunks->bind(1, experiment_id).bind(2, stream);
  Eigen::Index expected_first = 0;
  while (chunks->step()) {
    const auto first = static_cast<Eigen::Index>(chunks->int64(0));
    const auto count = static_cast<Eigen::Index>(chunks->int64(1));
    if (first != expected_first || first + count > total) {
      throw std::runtime_error("sample chunks of experiment " + std::to_string(experiment_id) +
                               " are not contiguous");
    }
    decode_columns(chunks->blob(2), columns, first, count);
    expected_first = first + count;
  }
}

}  // namespace

void insert_samples(Database& db, std::int64_t experiment_id,
                    const ident::MultirateRecord& record) {
  const Eigen::VectorXd* ticks[] = {&record.r, &record.u};
  if (record.r.size() > 0) insert_stream(db, experiment_id, "ticks", ticks);
  const Eigen::VectorXd* measurements[] = {&record.y_time, &record.y};
  if (record.y.size() > 0) insert_stream(db, experiment_id, "measurements", measurements);
}

void load_samples(Database& db, std::int64_t experiment_id, ident::MultirateRecord& record) {
  Eigen::VectorXd* ticks[] = {&record.r, &record.u};
  load_stream(db, experiment_id, "ticks", ticks);
  Eigen::VectorXd* measurements[] = {&record.y_time, &record.y};
  load_stream(db, experiment_id, "measurements", measurements);
}

}  // namespace vvt::server
