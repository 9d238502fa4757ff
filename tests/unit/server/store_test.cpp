#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include "io_thread.hpp"
#include "migrations.hpp"
#include "sample_chunks.hpp"
#include "server_test_support.hpp"
#include "store.hpp"

namespace vvt::server {
namespace {

using testing::make_temp_dir;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string db_path() const { return (dir_ / "store.db").string(); }
  std::filesystem::path dir_;
};

TEST_F(StoreTest, FreshDatabaseIsMigratedToTheNewestVersionInWalWithForeignKeys) {
  Store store(db_path());
  const auto migrations = embedded_migrations();
  ASSERT_FALSE(migrations.empty());
  EXPECT_EQ(store.schema_version(), migrations.back().version);
  store.write([&](Database& db) {
    auto mode = db.prepare("PRAGMA journal_mode");
    ASSERT_TRUE(mode->step());
    EXPECT_EQ(mode->text(0), "wal");
    auto fk = db.prepare("PRAGMA foreign_keys");
    ASSERT_TRUE(fk->step());
    EXPECT_EQ(fk->int64(0), 1);
    auto recorded = db.prepare("SELECT COUNT(*), MAX(version) FROM schema_migrations");
    ASSERT_TRUE(recorded->step());
    EXPECT_EQ(recorded->int64(0), static_cast<std::int64_t>(migrations.size()));
  });
}

// A reader sees the last committed state at once while the writer holds an open transaction (one
// shared connection would wait for it, or read the uncommitted row).
TEST_F(StoreTest, AReaderNeitherWaitsForTheWriterNorSeesItsUncommittedRows) {
  Store store(db_path());
  std::promise<void> inside;
  std::promise<void> release;
  auto writer = std::async(std::launch::async, [&] {
    store.write([&](Database& db) {
      Transaction tx(db);
      db.exec("INSERT INTO families(name, description, created_at) VALUES ('f', '', 'x')");
      inside.set_value();
      release.get_future().wait();
      tx.commit();
    });
  });
  inside.get_future().wait();
  const auto count = [&] {
    return store.read([](Database& db) {
      auto s = db.prepare("SELECT COUNT(*) FROM families");
      s->step();
      return s->int64(0);
    });
  };
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(count(), 0);
  EXPECT_TRUE(store.healthy());
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(1));
  release.set_value();
  writer.get();
  EXPECT_EQ(count(), 1);  // committed: the next read sees it
}

TEST_F(StoreTest, AReadConnectionRefusesToWrite) {
  Store store(db_path());
  EXPECT_THROW(store.read([](Database& db) {
    db.exec("INSERT INTO families(name, description, created_at) VALUES ('f', '', 'x')");
  }),
               DbError);
}

TEST_F(StoreTest, SqlOnAnIoThreadIsALogicError) {
  Store store(db_path());
  std::thread io([&] {
    const IoThreadMark mark;
    EXPECT_THROW(store.read([](Database&) { return 0; }), std::logic_error);
    EXPECT_THROW(store.write([](Database&) { return 0; }), std::logic_error);
  });
  io.join();
  EXPECT_NO_THROW(store.read([](Database&) { return 0; }));  // the mark is per thread
}

// More readers at once than the pool holds: each waits for a free connection, none fails.
TEST_F(StoreTest, ReadersBeyondThePoolWaitTheirTurn) {
  Store store(db_path(), 2);
  std::vector<std::future<std::int64_t>> reads;
  for (int i = 0; i < 8; ++i) {
    reads.push_back(std::async(std::launch::async, [&] {
      return store.read([](Database& db) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        auto s = db.prepare("SELECT COUNT(*) FROM schema_migrations");
        s->step();
        return s->int64(0);
      });
    }));
  }
  for (auto& r : reads) EXPECT_EQ(r.get(), static_cast<std::int64_t>(embedded_migrations().size()));
}

TEST_F(StoreTest, ReopeningAppliesNothingTwice) {
  { Store store(db_path()); }
  Store again(db_path());
  again.write([&](Database& db) {
    auto s = db.prepare("SELECT COUNT(*) FROM schema_migrations");
    ASSERT_TRUE(s->step());
    EXPECT_EQ(s->int64(0), static_cast<std::int64_t>(embedded_migrations().size()));
  });
}

TEST_F(StoreTest, RefusesADatabaseFromANewerVersion) {
  {
    Store store(db_path());
    store.write([](Database& db) {
      db.exec(
          "INSERT INTO schema_migrations(version, name, applied_at) VALUES (9999, 'future', 'x')");
    });
  }
  EXPECT_THROW(Store{db_path()}, MigrationError);
}

TEST_F(StoreTest, AFailingMigrationLeavesNothingBehind) {
  Database db(db_path());
  const Migration good[] = {{1, "0001_a", "CREATE TABLE a (x INTEGER);"}};
  EXPECT_EQ(apply_migrations(db, good), 1);
  const Migration bad[] = {{1, "0001_a", "CREATE TABLE a (x INTEGER);"},
                           {2, "0002_b", "CREATE TABLE b (x INTEGER); THIS IS NOT SQL;"}};
  EXPECT_THROW(apply_migrations(db, bad), DbError);
  EXPECT_EQ(schema_version(db), 1);
  auto s = db.prepare("SELECT COUNT(*) FROM sqlite_master WHERE name = 'b'");
  ASSERT_TRUE(s->step());
  EXPECT_EQ(s->int64(0), 0);  // the half-applied migration was rolled back
}

TEST_F(StoreTest, RejectsMigrationsOutOfOrder) {
  Database db(db_path());
  const Migration list[] = {{2, "0002_b", "SELECT 1;"}, {1, "0001_a", "SELECT 1;"}};
  EXPECT_THROW(apply_migrations(db, list), MigrationError);
}

TEST_F(StoreTest, SampleChunksRoundTripBitExactAcrossChunkBoundaries) {
  Store store(db_path());
  ident::MultirateRecord record;
  const Eigen::Index n = 2 * kSamplesPerChunk + 17;
  record.r = Eigen::VectorXd::LinSpaced(n, -1.0 / 3.0, 1e6 / 7.0);
  record.u = record.r.array().sin();
  record.y_time = Eigen::VectorXd::LinSpaced(n / 4, 0.0, 0.005 * static_cast<double>(n - 1));
  record.y = record.y_time.array().cos() * 1e-300;
  store.write([&](Database& db) {
    db.exec(
        "INSERT INTO experiments(id, kind, status, input_period_s, created_at) VALUES (1, "
        "'import', 'complete', 0.005, 'now')");
    Transaction tx(db);
    insert_samples(db, 1, record);
    tx.commit();
    ident::MultirateRecord back;
    load_samples(db, 1, back);
    EXPECT_EQ(back.r, record.r);
    EXPECT_EQ(back.u, record.u);
    EXPECT_EQ(back.y_time, record.y_time);
    EXPECT_EQ(back.y, record.y);
    auto chunks = db.prepare("SELECT COUNT(*) FROM sample_chunks WHERE stream = 'ticks'");
    ASSERT_TRUE(chunks->step());
    EXPECT_EQ(chunks->int64(0), 3);  // chunks, not one row per sample
  });
}

TEST_F(StoreTest, TransactionRollsBackUnlessCommitted) {
  Database db(db_path());
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (1)");
  }
  auto s = db.prepare("SELECT COUNT(*) FROM t");
  ASSERT_TRUE(s->step());
  EXPECT_EQ(s->int64(0), 0);
}

// Writes of ~3 KB each (a page and an overflow page, like a sample batch), `count` of them. When
// `select_open` is set the transaction commits while a SELECT of the same connection has stepped
// to a row and is not reset yet (the agent append did that with its last_seq lookup): SQLite's
// auto-checkpoint inside COMMIT then silently fails, and the log grew ~95 MB/s in a fleet run.
void write_batches(Store& store, int count, bool select_open) {
  store.write(
      [](Database& db) { db.exec("CREATE TABLE IF NOT EXISTS batch(id INTEGER PRIMARY KEY, b)"); });
  const std::vector<std::byte> payload(3000, std::byte{7});
  for (int i = 0; i < count; ++i) {
    store.write([&](Database& db) {
      Transaction tx(db);
      auto last = db.prepare("SELECT COUNT(*) FROM schema_migrations");
      if (select_open) {
        ASSERT_TRUE(last->step());
      }
      db.prepare("INSERT INTO batch(b) VALUES (?)")->bind_blob(1, payload).run();
      tx.commit();
    });
  }
}

TEST_F(StoreTest, TheLogStaysBoundedWhenAStatementIsStillSteppingAtCommit) {
  Store store(db_path());
  write_batches(store, 4000, true);  // ~8,000 frames, ~33 MB of log without a checkpoint
  const auto f = store.figures();
  EXPECT_GT(f.checkpoints, 0);
  // The log restarts after each checkpoint of ~1,000 frames: it stays near 4 MB.
  EXPECT_LT(f.log_bytes, std::int64_t{8} << 20) << "checkpoints " << f.checkpoints;
}

// Two readers that always hold a snapshot (back to back, overlapping): a passive checkpoint
// copies the log but the log cannot restart while a reader uses it, so it would grow for ever.
// From restart_frames on the checkpoint waits for the readers.
TEST_F(StoreTest, ReadersAlwaysHoldingASnapshotDoNotGrowTheLogBeyondTheRestartBound) {
  WalPolicy policy;
  policy.restart_frames = 3000;
  policy.restart_retry = std::chrono::milliseconds{0};  // a restart the readers starved: retry
  policy.size_limit_bytes = std::int64_t{4} << 20;
  Store store(db_path(), 2, policy);
  store.write(
      [](Database& db) { db.exec("CREATE TABLE IF NOT EXISTS batch(id INTEGER PRIMARY KEY, b)"); });
  std::atomic<bool> stop{false};
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&, r] {
      if (r == 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      while (!stop) {
        store.read([](Database& db) {
          auto s = db.prepare("SELECT id FROM batch ORDER BY id DESC LIMIT 1");
          s->step();
          std::this_thread::sleep_for(std::chrono::milliseconds(2));  // the snapshot is held
        });
      }
    });
  }
  write_batches(store, 4000, false);
  stop = true;
  for (auto& t : readers) t.join();
  const auto f = store.figures();
  EXPECT_GT(f.restart_checkpoints, 0);
  // restart_frames pages plus what one write adds, and the file cut back to the limit.
  EXPECT_LE(f.log_bytes, (3000 + 100) * std::int64_t{4096}) << "restarts " << f.restart_checkpoints;
}

}  // namespace
}  // namespace vvt::server
