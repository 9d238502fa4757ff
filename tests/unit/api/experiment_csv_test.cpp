// The experiment CSV reader's text metadata: it ends up in JSON (the experiment's record, the
// API), so anything but well-formed UTF-8 is refused naming the line; the fuzz target of the
// HTTP path found an import whose "# \x80..." line became a 500.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "vvt/api/experiment_csv.hpp"

namespace vvt::api {
namespace {

const char* kRows = "t,r,u,y\n0,2,-0.75,14\n0.005,26,1.6,\n0.01,2,-0.75,\n0.015,26,1.6,\n";

ExperimentCsv read_text(const std::string& text) {
  std::istringstream in(text);
  return read_experiment_csv(in);
}

TEST(ExperimentCsvMetadata, WellFormedUtf8IsKept) {
  const auto csv = read_text(
      "# bench: Pr\xc3\xbc"
      "fstand \xe2\x9c\x93 \xf0\x9f\x9a\x97\n" +
      std::string(kRows));
  ASSERT_TRUE(csv.metadata.bench.has_value());
  EXPECT_EQ(*csv.metadata.bench,
            "Pr\xc3\xbc"
            "fstand \xe2\x9c\x93 \xf0\x9f\x9a\x97");
}

TEST(ExperimentCsvMetadata, MalformedUtf8IsRefusedNamingTheLine) {
  for (const std::string bad : {
           "\x80input_period_s",  // a continuation byte first
           "bench\xc3",           // cut short at the end
           "\xc0\xaf",            // overlong '/'
           "\xed\xa0\x80",        // a UTF-16 surrogate
           "\xf4\x90\x80\x80",    // past U+10FFFF
           "\xff",
       }) {
    for (const std::string& line : {"# " + bad + ": 1\n", "# note: " + bad + "\n"}) {
      try {
        read_text("# kp: 0.1\n" + line + kRows);
        FAIL() << "accepted: " << line;
      } catch (const CsvError& e) {
        EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("UTF-8"), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace vvt::api
