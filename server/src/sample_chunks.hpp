#pragma once
// Samples are stored in chunks of fixed-width records of little-endian float64 values, e.g. the
// (r, u) pair of every control tick: compact and exact (bit-for-bit the doubles that were
// imported).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "database.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server {

inline constexpr Eigen::Index kSamplesPerChunk = 4096;

// Interleaves the columns (all of equal length) row by row for rows [first, first + count).
std::vector<std::byte> encode_columns(std::span<const Eigen::VectorXd* const> columns,
                                      Eigen::Index first, Eigen::Index count);
// Appends the decoded rows of one chunk to the columns (which are resized).
void decode_columns(std::span<const std::byte> data, std::span<Eigen::VectorXd* const> columns,
                    Eigen::Index first, Eigen::Index count);

// Inserts every chunk of the record (call inside a transaction).
void insert_samples(Database& db, std::int64_t experiment_id, const ident::MultirateRecord& record);
// Loads the samples of an experiment into record (r, u, y_time, y); input_period_s is left alone.
void load_samples(Database& db, std::int64_t experiment_id, ident::MultirateRecord& record);

}  // namespace vvt::server
