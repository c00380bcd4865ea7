// The one CSV field splitter (csv.h): every comma separates, nothing is quoted, spaces are
// kept or trimmed as asked.
#include "canyon/gnss/csv.h"

#include <string_view>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::gnss {
namespace {

using Fields = std::vector<std::string_view>;

TEST(Csv, EveryCommaSeparates) {
  EXPECT_EQ(SplitCsvFields("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvFields("a,,c,"), (Fields{"a", "", "c", ""}));
  EXPECT_EQ(SplitCsvFields(",,"), (Fields{"", "", ""}));
  EXPECT_EQ(SplitCsvFields(""), (Fields{""}));
  EXPECT_EQ(SplitCsvFields("one"), (Fields{"one"}));
  // No quoting: a quote is a character like any other.
  EXPECT_EQ(SplitCsvFields("\"a,b\",c"), (Fields{"\"a", "b\"", "c"}));
}

TEST(Csv, SpacesKeptOrTrimmed) {
  const std::string_view line = " 22.3 ,\t114.1,  5 \r";
  EXPECT_EQ(SplitCsvFields(line), (Fields{" 22.3 ", "\t114.1", "  5 \r"}));
  EXPECT_EQ(SplitCsvFields(line, CsvSpaces::kTrim), (Fields{"22.3", "114.1", "5"}));
  EXPECT_EQ(SplitCsvFields(" , ", CsvSpaces::kTrim), (Fields{"", ""}));
}

TEST(Csv, FieldsAreViewsIntoTheLine) {
  const std::string_view line = "x,yy,zzz";
  const Fields f = SplitCsvFields(line);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1].data(), line.data() + 2);
  EXPECT_EQ(f[2].data(), line.data() + 5);
}

}  // namespace
}  // namespace canyon::gnss
