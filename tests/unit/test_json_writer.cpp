// src/json_writer.hpp: the one writer of bumpkit's JSON reports.
#include "json_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bumpkit {
namespace {

TEST(JsonWriter, ObjectsKeepInsertionOrderOnOneLine) {
    json::Array files;
    files.string("a.png").string("b.png");
    const std::string text = json::Object()
                                 .integer("width", 8)
                                 .integer("height", 4)
                                 .string("edge", "wrap")
                                 .number("gain", 0.25)
                                 .boolean("pass", false)
                                 .null("none")
                                 .array("files", files)
                                 .object("ops", json::Object().integer("mul", 3))
                                 .line();
    EXPECT_EQ(text,
              "{\"width\": 8, \"height\": 4, \"edge\": \"wrap\", \"gain\": 0.25, \"pass\": false, "
              "\"none\": null, \"files\": [\"a.png\", \"b.png\"], \"ops\": {\"mul\": 3}}\n");
}

TEST(JsonWriter, NumbersUseSignificantDigitsAndNeverNanOrInf) {
    EXPECT_EQ(json::number(1e-7), "1e-07");
    EXPECT_EQ(json::number(1.0 / 3.0), "0.333333");
    EXPECT_EQ(json::number(1.0 / 3.0, 4), "0.3333");
    EXPECT_EQ(json::number(0.1f, 9), "0.100000001");
    EXPECT_EQ(json::number(std::numeric_limits<double>::quiet_NaN()), "null");
    EXPECT_EQ(json::number(std::numeric_limits<double>::infinity()), "null");
    EXPECT_EQ(json::number(-std::numeric_limits<double>::infinity()), "null");
    EXPECT_EQ(json::Object().number("max_deg", std::nan("")).str(), "{\"max_deg\": null}");
    EXPECT_EQ(json::Array().number(std::numeric_limits<double>::infinity()).str(), "[null]");
}

TEST(JsonWriter, StringsAreEscaped) {
    EXPECT_EQ(json::quote("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\u000ad\\u0001\"");
    EXPECT_EQ(json::Object().string("k\"", "v").str(), "{\"k\\\"\": \"v\"}");
}

TEST(JsonWriter, ArraysCanPrintOneItemPerLine) {
    json::Array rows;
    rows.one_per_line();
    EXPECT_EQ(rows.str(), "[\n]");
    rows.raw("{\"a\": 1}").raw("{\"a\": 2}");
    EXPECT_EQ(rows.str(), "[\n  {\"a\": 1},\n  {\"a\": 2}\n]");
    EXPECT_EQ(json::Array().str(), "[]");
}

}  // namespace
}  // namespace bumpkit
