#include "formats/csv.h"

#include <gtest/gtest.h>

#include "formats/error.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

TEST(Csv, ParsesHeaderRowsAndLines) {
  CsvTable t = ParseCsv("a,b\n\n1, 2\r\n3,4\n", "x.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][1], "2");
  EXPECT_EQ(t.lines[0], 3);
  EXPECT_EQ(t.lines[1], 4);
  EXPECT_EQ(t.Column("b"), 1);
  EXPECT_EQ(t.Column("c"), -1);
}

TEST(Csv, RejectsWrongCellCountWithLine) {
  try {
    ParseCsv("a,b\n1,2\n3\n", "x.csv");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("x.csv:3"), std::string::npos);
  }
}

TEST(Csv, RejectsEmptyFile) { EXPECT_THROW(ParseCsv("\n\n", "e.csv"), FormatError); }

TEST(Csv, StrictNumbers) {
  double v;
  EXPECT_TRUE(ParseDouble("1.5e3", &v));
  EXPECT_EQ(v, 1500);
  EXPECT_FALSE(ParseDouble("1.5x", &v));
  EXPECT_FALSE(ParseDouble("", &v));
  long long i;
  EXPECT_TRUE(ParseInt64("-42", &i));
  EXPECT_FALSE(ParseInt64("4.2", &i));
}

TEST(Csv, FormatDoubleRoundTrips) {
  for (double v : {0.1, 1.0 / 3.0, 123456.789012345, -2e-300}) {
    double back;
    ASSERT_TRUE(ParseDouble(FormatDouble(v), &back));
    EXPECT_EQ(back, v);
  }
}

TEST(Csv, WriteReadRoundTrip) {
  test::TempDir d("csv");
  WriteCsv(d / "t.csv", {"x", "y"}, {{"1", "2"}, {"3", "4"}});
  CsvTable t = ReadCsv(d / "t.csv");
  EXPECT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][0], "3");
}

}  // namespace
}  // namespace hm::formats
