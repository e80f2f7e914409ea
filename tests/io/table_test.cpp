#include "pzt/io/table.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

class io_TableTest : public test_support::ScratchDirTest {
 protected:
  std::string ErrorOf(const std::string& path) {
    try {
      ReadTable(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(io_TableTest, ReadsHeaderedCsvAndHeaderlessWhitespace) {
  const Table a = ReadTable(Write("a.csv", "# comment\nt_s,voltage_V\n0,1\n0.1,2.5\n"));
  ASSERT_EQ(a.rows(), 2u);
  EXPECT_EQ(a.header[1], "voltage_V");
  EXPECT_EQ(a.columns[1][1], 2.5);
  EXPECT_EQ(a.line_of_row[0], 3);
  EXPECT_EQ(FindColumn(a, "VOLTAGE_V"), 1);
  EXPECT_EQ(FindColumn(a, "2"), 1);
  const Table b = ReadTable(Write("b.dat", "1.0   2.0\t3\n4 5 6\n"));
  EXPECT_EQ(b.columns.size(), 3u);
  EXPECT_EQ(b.columns[2][1], 6.0);
  const Table c = ReadTable(Write("c.csv", "1;2\n3;4\n"));
  EXPECT_EQ(c.columns[1][1], 4.0);
}

TEST_F(io_TableTest, ReadsTheDelimitersCommentsQuotesAndDecimalCommasOfLabFiles) {
  // Names with spaces: the tab separates them; the values' decimal commas follow.
  const Table tab = ReadTable(Write("tab.txt", "% DAQ export\nTime (ms)\tPos (um)\n0,5\t1,25\n"));
  ASSERT_EQ(tab.header.size(), 2u);
  EXPECT_EQ(tab.header[0], "Time (ms)");
  EXPECT_EQ(tab.columns[1][0], 1.25);
  // Aligned numbers with tabs and spaces mixed stay whitespace-separated.
  EXPECT_EQ(ReadTable(Write("aligned.dat", "1.5 \t 2\t\t3\n")).columns.size(), 3u);
  const Table semi =
      ReadTable(Write("semi.csv", "; comment\n\"t; ms\";\"say \"\"x\"\"\"\n1,5;-2,0e-3\n"));
  EXPECT_EQ(semi.header[0], "t; ms");
  EXPECT_EQ(semi.header[1], "say \"x\"");
  EXPECT_EQ(semi.columns[0][0], 1.5);
  EXPECT_EQ(semi.columns[1][0], -2e-3);
  // A comma-separated file has no decimal commas: "1,5" is two fields.
  EXPECT_EQ(ReadTable(Write("comma.csv", "1,5\n2,6\n")).columns.size(), 2u);
}

TEST(io_Table, SplitColumnNameReadsUnitsInBracketsSuffixesAndMicroSigns) {
  const auto is_unit = [](const std::string& u) { return u == "ms" || u == "um" || u == "v"; };
  const ColumnName paren = SplitColumnName("Time (ms)", is_unit);
  EXPECT_EQ(paren.base, "time");
  EXPECT_EQ(paren.unit, "ms");
  EXPECT_TRUE(paren.bracketed);
  EXPECT_EQ(SplitColumnName("Pos [\xC2\xB5m]", is_unit).unit, "um");
  EXPECT_EQ(SplitColumnName("Pos (\xCE\xBCm)", is_unit).unit, "um");
  EXPECT_EQ(SplitColumnName("Pos (inch)", is_unit).unit, "inch");  // declared, though unknown
  EXPECT_EQ(SplitColumnName("displacement_um", is_unit).base, "displacement");
  const ColumnName plain = SplitColumnName("u_in", is_unit);  // "_in" is no unit
  EXPECT_EQ(plain.base, "u_in");
  EXPECT_EQ(plain.unit, "");
}

TEST_F(io_TableTest, ErrorsNameFileLineAndColumn) {
  std::string msg = ErrorOf(Write("bad.csv", "t,u\n0,1\n0.1,abc\n"));
  EXPECT_NE(msg.find("bad.csv:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("column 2 (u)"), std::string::npos) << msg;
  msg = ErrorOf(Write("nan.csv", "0,1\n0.1,nan\n"));
  EXPECT_NE(msg.find("nan.csv:2"), std::string::npos) << msg;
  msg = ErrorOf(Write("ragged.csv", "0,1\n0.1\n"));
  EXPECT_NE(msg.find("ragged.csv:2"), std::string::npos) << msg;
  msg = ErrorOf(Write("empty.csv", "# nothing\n"));
  EXPECT_NE(msg.find("no data"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf(Path("missing.csv")).find("cannot open"), std::string::npos);
  const Table t = ReadTable(Write("ok.csv", "t,u\n0,1\n"));
  EXPECT_THROW(FindColumn(t, "voltage"), InputError);
  EXPECT_THROW(FindColumn(t, "3"), InputError);
}

TEST_F(io_TableTest, AtomicWriteLeavesNoTemporaryFiles) {
  const std::string path = Path("out.csv");
  std::vector<double> a{1, 2}, b{3, 4};
  WriteCsvAtomically(path, {"a", "b"}, {&a, &b});
  const Table t = ReadTable(path);
  EXPECT_EQ(t.columns[1][1], 4.0);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_THROW(WriteFileAtomically(Path("no/such/dir/x"), "x"), InputError);
}

}  // namespace
}  // namespace pzt
