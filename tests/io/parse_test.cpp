#include "pzt/io/parse.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/table.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

using namespace std::string_literals;

TEST(io_Parse, ANumberIsTheWholeTextOrAnError) {
  double v = -1.0;
  EXPECT_EQ(ParseDouble("0.333", &v), "");
  EXPECT_EQ(v, 0.333);
  EXPECT_EQ(ParseDouble("-2.5e-3", &v), "");
  EXPECT_EQ(v, -2.5e-3);
  // What std::stod accepts as 0.3 and 166: a damaged cell, never its prefix.
  v = -1.0;
  EXPECT_EQ(ParseDouble("0.3x", &v), "'0.3x' is not a number (junk after '0.3')");
  EXPECT_EQ(ParseDouble("166.", &v), "");  // a number; a cut one is caught by row checks
  EXPECT_NE(ParseDouble("1.2.3", &v), "");
  EXPECT_NE(ParseDouble(" 1", &v), "");
  EXPECT_NE(ParseDouble("1 ", &v), "");
  EXPECT_NE(ParseDouble("", &v), "");
  EXPECT_NE(ParseDouble("1\0"s + "2", &v), "");
  EXPECT_EQ(v, 166.0);
  EXPECT_NE(ParseDouble("nan", &v).find("NaN"), std::string::npos);
  EXPECT_NE(ParseDouble("-inf", &v).find("infinite"), std::string::npos);
  EXPECT_NE(ParseDouble("1e400", &v).find("beyond the range of a double"), std::string::npos);
}

TEST(io_Parse, TinySubnormalNumbersAreNumbers) {
  double v = 0.0;
  EXPECT_EQ(ParseDouble("1e-320", &v), "");
  EXPECT_GT(v, 0.0);
  EXPECT_LT(v, 1e-310);
  EXPECT_EQ(ParseDouble("-4.9e-324", &v), "");
  EXPECT_LT(v, 0.0);
}

TEST(io_Parse, IntegersAreDigitsInRange) {
  long long v = 0;
  EXPECT_EQ(ParseInteger("-42", &v), "");
  EXPECT_EQ(v, -42);
  EXPECT_NE(ParseInteger("4.0", &v), "");
  EXPECT_NE(ParseInteger("4x", &v), "");
  EXPECT_NE(ParseInteger("-", &v), "");
  EXPECT_NE(ParseInteger("99999999999999999999", &v).find("out of range"), std::string::npos);
  EXPECT_NE(ParseInteger("0", &v, 1, 10).find("out of range (1 to 10)"), std::string::npos);
  std::uint64_t u = 0;
  EXPECT_EQ(ParseUnsigned("18446744073709551615", &u), "");
  EXPECT_EQ(u, 18446744073709551615ULL);
  EXPECT_NE(ParseUnsigned("18446744073709551616", &u), "");
  EXPECT_NE(ParseUnsigned("-1", &u), "");  // strtoull would wrap it to 2^64 - 1
  EXPECT_THROW(ToInteger("12abc", "--seeds"), InvalidArgument);
  try {
    ToDouble("3V", "--u-limit");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "--u-limit: '3V' is not a number (junk after '3')");
  }
}

TEST(io_Parse, PrintableEscapesWhatATerminalWouldInterpret) {
  EXPECT_EQ(Printable("t_s,u_V"), "t_s,u_V");
  EXPECT_EQ(Printable("a\0b"s), "a\\x00b");
  EXPECT_EQ(Printable("\x1b[31mred"), "\\x1B[31mred");
  EXPECT_EQ(Printable("x\ty\r\n"), "x\\ty\\r\\n");
  EXPECT_EQ(Printable("\xc2\xb5m"), "\xc2\xb5m");  // UTF-8 "um" with a micro sign stays
  EXPECT_EQ(Printable("\xff\xfe"), "\\xFF\\xFE");
  EXPECT_EQ(Printable(std::string(100, 'a'), 10), "aaaaaaaaaa...");
  EXPECT_EQ(NotTextProblem("t_s,u_V\n0,1\n"), "");
  EXPECT_NE(NotTextProblem("\xff\xfet\0_\0s\0"s).find("UTF-16"), std::string::npos);
  EXPECT_NE(NotTextProblem("t\0_\0s\0"s).find("NUL"), std::string::npos);
}

class io_ReaderMessages : public test_support::ScratchDirTest {
 protected:
  template <typename F>
  std::string ErrorOf(F read) {
    try {
      read();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(io_ReaderMessages, TableReadsBomAndSubnormalsAndRefusesUtf16) {
  const Table t = ReadTable(Write("bom.csv", "\xEF\xBB\xBFt_s,u_V\n0,1e-320\n1,2\n"));
  EXPECT_EQ(t.header[0], "t_s");
  EXPECT_EQ(FindColumn(t, "t_s"), 0);
  EXPECT_GT(t.columns[1][0], 0.0);
  // "t_s,u_V\n0,1\n" in UTF-16LE with its byte-order mark.
  std::string utf16 = "\xFF\xFE";
  for (char c : std::string("t_s,u_V\n0,1\n")) utf16 += std::string(1, c) + '\0';
  const std::string msg = ErrorOf([&] { ReadTable(Write("utf16.csv", utf16)); });
  EXPECT_NE(msg.find("utf16.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("UTF-16"), std::string::npos) << msg;
  EXPECT_NE(msg.find("iconv"), std::string::npos) << msg;
}

TEST_F(io_ReaderMessages, TableEscapesControlCharactersAndNamesTheCell) {
  const std::string msg =
      ErrorOf([&] { ReadTable(Write("esc.csv", "t,u\n0,1\n1,\x1b]0;pwned\x07\n")); });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_NE(msg.find("esc.csv:3: field 'column 2 (u)': '\\x1B]0;pwned\\x07' is not a number"),
            std::string::npos)
      << msg;
  const std::string big = ErrorOf([&] { ReadTable(Write("big.csv", "t,u\n0,1e400\n")); });
  EXPECT_NE(big.find("big.csv:2"), std::string::npos) << big;
  EXPECT_NE(big.find("beyond the range"), std::string::npos) << big;
}

TEST_F(io_ReaderMessages, JsonOverflowNamesTheFileLineAndKey) {
  const std::string gains =
      Write("gains.json", "{\n  \"Kp\": 1.0,\n  \"Ki\": 1e400,\n  \"Kd\": 0\n}\n");
  std::string msg = ErrorOf([&] { ReadJsonFile(gains); });
  EXPECT_NE(msg.find("gains.json:3: field 'Ki': "), std::string::npos) << msg;
  EXPECT_NE(msg.find("'1e400' is beyond the range of a double"), std::string::npos) << msg;
  const std::string nested =
      Write("plant.json", "{\"parameters\": {\"m\": 1, \"k\": [1, 2, -1e999]}}");
  msg = ErrorOf([&] { ReadJsonFile(nested); });
  EXPECT_NE(msg.find("field 'parameters.k[2]'"), std::string::npos) << msg;
  msg = ErrorOf([&] { ReadJsonFile(Write("syntax.json", "{\"Kp\": 1.0x}")); });
  EXPECT_NE(msg.find("syntax.json:1: field 'Kp': invalid JSON at column"), std::string::npos)
      << msg;
  msg = ErrorOf([&] { ReadJsonFile(Write("utf16.json", "\xFF\xFE{\0}\0"s)); });
  EXPECT_NE(msg.find("UTF-16"), std::string::npos) << msg;
  // A UTF-8 byte-order mark is allowed, as JSON parsers do.
  EXPECT_EQ(ReadJsonFile(Write("bom.json", "\xEF\xBB\xBF{\"Kp\": 2}")).at("Kp"), 2);
}

}  // namespace
}  // namespace pzt
