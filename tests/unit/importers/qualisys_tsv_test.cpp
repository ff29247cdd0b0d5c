// The QTM TSV parser: header, column naming line, millimetres to metres, dropouts, and errors that name the line,
// the column and the marker.
#include <gtest/gtest.h>

#include <sstream>

#include "importers/qualisys_tsv.hpp"

namespace graspd::importers {
namespace {

const std::string kHeader =
    "NO_OF_FRAMES\t3\nNO_OF_CAMERAS\t7\nNO_OF_MARKERS\t2\nFREQUENCY\t100\nDATA_INCLUDED\t3D\n"
    "MARKER_NAMES\ta\tb\nTRAJECTORY_TYPES\tMeasured\tMixed\n";
const std::string kColumns = "Frame\tTime\ta X\ta Y\ta Z\tb X\tb Y\tb Z\t\n";

core::Result<MarkerTake> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_qualisys_tsv(in, "take.tsv");
}

std::string error_of(const std::string& text) {
  auto r = parse(text);
  return r ? std::string("(no error)") : r.error().message;
}

TEST(QualisysTsv, ReadsMarkersInMetresWithDropoutsAsMissing) {
  auto r = parse(kHeader + kColumns +
                 "1\t0.00000\t100.0\t-200.5\t1000\t1\t2\t3\t\n"
                 "2\t0.01000\t\t\t\tNaN\tNaN\tNaN\n"
                 "3\t0.02000\t101.0\t-200.5\t1000\t1\t2\t3\n");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->frequency_hz, 100.0);
  ASSERT_EQ(r->frames(), 3u);
  ASSERT_EQ(r->names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r->trajectory_types[1], "Mixed");
  ASSERT_TRUE(r->tracks[0][0]);
  EXPECT_NEAR(r->tracks[0][0]->x, 0.1, 1e-12);
  EXPECT_NEAR(r->tracks[0][0]->y, -0.2005, 1e-12);
  EXPECT_NEAR(r->tracks[0][0]->z, 1.0, 1e-12);
  EXPECT_FALSE(r->tracks[0][1]);
  EXPECT_FALSE(r->tracks[1][1]);
  EXPECT_NEAR(r->time_s[2], 0.02, 1e-12);
  EXPECT_EQ(r->index_of("b"), 1u);
  EXPECT_FALSE(r->index_of("c"));
}

TEST(QualisysTsv, ExportsWithoutTheNamingLineOrTheFrameAndTimeColumnsAreRead) {
  const std::string rows = "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t7\t8\t9\t\t\t\n";
  auto no_naming = parse(kHeader + rows);
  ASSERT_TRUE(no_naming) << no_naming.error().message;
  EXPECT_EQ(no_naming->frames(), 3u);
  EXPECT_NEAR(no_naming->time_s[1], 0.01, 1e-12);
  EXPECT_NEAR(no_naming->tracks[0][2]->z, 0.009, 1e-12);
  EXPECT_FALSE(no_naming->tracks[1][2]);
  // X Y Z only: the times come from FREQUENCY (100 Hz).
  const std::string xyz = "1\t2\t3\t4\t5\t6\n1\t2\t3\t4\t5\t6\n7\t8\t9\tNaN\tNaN\tNaN\n";
  for (const std::string& text : {kHeader + xyz, kHeader + "a X\ta Y\ta Z\tb X\tb Y\tb Z\n" + xyz}) {
    auto r = parse(text);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->frames(), 3u);
    EXPECT_NEAR(r->time_s[2], 0.02, 1e-12);
    EXPECT_NEAR(r->tracks[0][2]->x, 0.007, 1e-12);
    EXPECT_FALSE(r->tracks[1][2]);
  }
  EXPECT_NE(error_of(kHeader + "1\t2\t3\t4\t5\n")
                .find("line 8: 5 columns, expected 8 (Frame, Time and X Y Z for each "
                      "of the 2 markers) or 6 (X Y Z only)"),
            std::string::npos)
      << error_of(kHeader + "1\t2\t3\t4\t5\n");
}

TEST(QualisysTsv, TheLastMarkersDropoutIsEmptyCellsAtTheRowsEndWithOrWithoutQtmsTrailingTab) {
  auto r =
      parse(kHeader + kColumns + "1\t0.00\t1\t2\t3\t\t\t\t\n2\t0.01\t1\t2\t3\t4\t5\t6\t\n3\t0.02\t1\t2\t3\t\t\t\n");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->tracks[1][0]);
  EXPECT_TRUE(r->tracks[1][1]);
  EXPECT_FALSE(r->tracks[1][2]);
  EXPECT_TRUE(r->tracks[0][2]);
}

TEST(QualisysTsv, ABadHeaderIsRefusedNamingTheKey) {
  EXPECT_NE(error_of("NO_OF_FRAMES\t3\nMARKER_NAMES\ta\tb\n" + kColumns).find("take.tsv: header: FREQUENCY missing"),
            std::string::npos);
  EXPECT_NE(error_of("NO_OF_FRAMES\t3\nFREQUENCY\tfast\nMARKER_NAMES\ta\tb\n" + kColumns).find("line 2: FREQUENCY"),
            std::string::npos);
  EXPECT_NE(error_of("NO_OF_FRAMES\t3\nNO_OF_MARKERS\t3\nFREQUENCY\t100\nMARKER_NAMES\ta\tb\n" + kColumns)
                .find("line 2: NO_OF_MARKERS: says 3, MARKER_NAMES lists 2"),
            std::string::npos);
  EXPECT_NE(error_of(kHeader).find("no column naming line"), std::string::npos);
  EXPECT_NE(error_of(kHeader + kColumns + "1\t0\t1\t2\t3\t4\t5\t6\n").find("NO_OF_FRAMES says 3, the table has 1 rows"),
            std::string::npos);
}

TEST(QualisysTsv, ABadColumnNameIsRefusedNamingTheLineAndColumn) {
  const std::string cols = "Frame\tTime\ta X\ta Y\ta Z\tc X\tb Y\tb Z\n";
  EXPECT_NE(error_of(kHeader + cols).find("take.tsv line 8: column 6: expected \"b X\", got \"c X\""),
            std::string::npos)
      << error_of(kHeader + cols);
  EXPECT_NE(error_of(kHeader + "Frame\tTime\ta X\ta Y\ta Z\n").find("line 8: 5 columns, expected 8"),
            std::string::npos);
}

TEST(QualisysTsv, ABadCellIsRefusedNamingTheLineColumnAndMarker) {
  const std::string e = error_of(kHeader + kColumns + "1\t0.0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5x\t6\n");
  EXPECT_NE(e.find("take.tsv line 10: column 7 (b Y): expected a number in mm, empty or NaN, got \"5x\""),
            std::string::npos)
      << e;
  EXPECT_NE(error_of(kHeader + kColumns + "1\t0.0\t1\t2\t3\t4\t5\n").find("line 9: 7 columns, expected 8"),
            std::string::npos);
  EXPECT_NE(error_of(kHeader + kColumns + "1\t0.0\t1\t2\t3\t4\t5\t6\n2\t0.0\t1\t2\t3\t4\t5\t6\n")
                .find("line 10: column 2 (Time): 0.0 is not after the previous row's"),
            std::string::npos);
}

}  // namespace
}  // namespace graspd::importers
