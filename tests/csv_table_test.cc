// The shared CSV table reader (engine/io/csv_table.h): what it reports, where, and in which order.
#include "engine/io/csv_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace fps::engine {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(CsvTable, ReadsRowsSkippingCommentsAndBlankLines) {
  const std::string f = WriteTemp("csv_ok.csv", "# a comment\n\nt_s, x_m\n0, 1.5\r\n# mid comment\n 2 ,\t3e-1\n");
  ProblemSink sink("scenario.yaml");
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  EXPECT_TRUE(ReadCsvRows(sink, "a.b", f, {"t_s", "x_m"}, rows, lines));
  EXPECT_TRUE(sink.empty());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<double>{0.0, 1.5}));
  EXPECT_EQ(rows[1], (std::vector<double>{2.0, 0.3}));
  EXPECT_EQ(lines, (std::vector<int>{4, 6}));
}

TEST(CsvTable, ProblemsComeInLineOrderWithFileAndKey) {
  // Line 3: a bad number; line 4: the visitor's own check; line 5: a trailing comma makes 3 cells.
  const std::string f = WriteTemp("csv_bad.csv", "t_s,x_m\n0,1\n1,abc\n0.5,2\n2,3,\n");
  ProblemSink sink("scenario.yaml");
  double prev = -1.0;
  const CsvReadResult r = ReadCsvTable(
      sink, "k.csv", f, {"t_s", "x_m"},
      [&](int, const std::vector<double>& v, bool all_numbers, const CsvRowProblem& problem) {
        if (!all_numbers) {
          EXPECT_TRUE(std::isnan(v[1]));
        }
        if (v[0] <= prev) problem("not increasing");
        prev = v[0];
      });
  EXPECT_TRUE(r.opened);
  EXPECT_TRUE(r.have_header);
  EXPECT_EQ(r.problems, 3);
  EXPECT_EQ(r.last_line, 5);
  ASSERT_EQ(sink.problems().size(), 3u);
  const auto& ps = sink.problems();
  for (const auto& p : ps) {
    EXPECT_EQ(p.path, "k.csv");
    EXPECT_EQ(p.file, f);
  }
  EXPECT_EQ(ps[0].line, 3);
  EXPECT_NE(ps[0].message.find("column 2: expected a number, got 'abc'"), std::string::npos);
  EXPECT_EQ(ps[1].line, 4);
  EXPECT_EQ(ps[1].message, "not increasing");
  EXPECT_EQ(ps[2].line, 5);
  EXPECT_NE(ps[2].message.find("expected 2 values (t_s,x_m), got 3"), std::string::npos);
}

TEST(CsvTable, ListsTenProblemsThenCountsTheRest) {
  std::string text = "a,b\n";
  for (int i = 0; i < 14; ++i) text += "x,1\n";
  const std::string f = WriteTemp("csv_many.csv", text);
  ProblemSink sink("scenario.yaml");
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  EXPECT_FALSE(ReadCsvRows(sink, "k", f, {"a", "b"}, rows, lines));
  ASSERT_EQ(sink.problems().size(), static_cast<std::size_t>(kMaxCsvProblems) + 1);
  EXPECT_EQ(sink.problems()[kMaxCsvProblems - 1].line, kMaxCsvProblems + 1);
  EXPECT_EQ(sink.problems().back().message, "4 further problem(s) not shown");
  EXPECT_TRUE(rows.empty());
}

TEST(CsvTable, WrongHeaderStopsEmptyTableAndMissingFileAreReported) {
  ProblemSink sink("scenario.yaml");
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  const std::string wrong = WriteTemp("csv_header.csv", "# c\nt,x\nnot,numbers\n");
  EXPECT_FALSE(ReadCsvRows(sink, "k", wrong, {"t_s", "x_m"}, rows, lines));
  ASSERT_EQ(sink.problems().size(), 1u);  // the rows after a wrong header are not judged
  EXPECT_EQ(sink.problems()[0].line, 2);
  EXPECT_EQ(sink.problems()[0].message, "header must be 't_s,x_m', got 't,x'");

  const std::string empty = WriteTemp("csv_empty.csv", "# only a comment\n\n");
  EXPECT_FALSE(ReadCsvRows(sink, "k", empty, {"t_s", "x_m"}, rows, lines));
  ASSERT_EQ(sink.problems().size(), 2u);
  EXPECT_EQ(sink.problems()[1].message, "empty table: expected the header t_s,x_m");

  EXPECT_FALSE(ReadCsvRows(sink, "k", ::testing::TempDir() + "no_such.csv", {"t_s"}, rows, lines));
  ASSERT_EQ(sink.problems().size(), 3u);
  EXPECT_EQ(sink.problems()[2].message, "cannot open the table");
}

}  // namespace
}  // namespace fps::engine
