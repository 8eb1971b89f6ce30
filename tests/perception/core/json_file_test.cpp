// JSON input files (json_file.h): every failure names the file and the field's path.
#include "perception/core/json_file.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using nlohmann::json;

// Runs `read` and expects an InputError naming `file` and `field`, whose message holds `text`.
template <typename Read>
void ExpectError(Read read, const std::string& file, const std::string& field,
                 const std::string& text) {
  try {
    read();
    FAIL() << "no error for field '" << field << "'";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), file) << error.what();
    EXPECT_EQ(error.field(), field) << error.what();
    EXPECT_NE(std::string(error.what()).find(text), std::string::npos) << error.what();
  }
}

TEST(JsonFileTest, ReadsAFile) {
  testing::TempDir dir;
  const json value = ReadJsonFile(dir.Write("a.json", R"({"x": [1, 2.5], "name": "cup"})"));
  EXPECT_EQ(value.at("name"), "cup");
  EXPECT_DOUBLE_EQ(value.at("x")[1].get<double>(), 2.5);
}

TEST(JsonFileTest, MissingFolderOrBadJsonNamesTheFile) {
  testing::TempDir dir;
  ExpectError([&] { ReadJsonFile(dir.File("missing.json")); }, dir.File("missing.json"), "",
              "does not exist");
  std::filesystem::create_directories(dir.File("folder.json"));
  ExpectError([&] { ReadJsonFile(dir.File("folder.json")); }, dir.File("folder.json"), "",
              "folder");
  const std::string broken = dir.Write("broken.json", R"({"a": 1,)");
  ExpectError([&] { ReadJsonFile(broken); }, broken, "", "not valid JSON");
  const std::string empty = dir.Write("empty.json", "");
  ExpectError([&] { ReadJsonFile(empty); }, empty, "", "not valid JSON");
}

TEST(JsonFileTest, TypedFieldsOfAnObject) {
  const json value = json::parse(R"({"name": "cup", "mass": 0.25, "id": 3, "k": [1, 2, 3.5],
      "box": [4, 5, 6, 7], "axis": [0, 0, 1], "list": [true], "nested": {"depth": 2}})");
  const JsonObjectReader reader("f.json", value);
  EXPECT_TRUE(reader.Has("name"));
  EXPECT_FALSE(reader.Has("colour"));
  EXPECT_EQ(reader.String("name"), "cup");
  EXPECT_DOUBLE_EQ(reader.Number("mass"), 0.25);
  EXPECT_DOUBLE_EQ(reader.Number("id"), 3.0);  // an integer is a number too
  EXPECT_EQ(reader.Integer("id"), 3);
  EXPECT_EQ(reader.Numbers("k", 3), (std::vector<double>{1.0, 2.0, 3.5}));
  EXPECT_EQ(reader.Integers("box", 4), (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(reader.Vector3("axis"), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(reader.Array("list").size(), 1u);
  EXPECT_EQ(reader.Object("nested").Integer("depth"), 2);
  EXPECT_EQ(reader.Path("name"), "name");
  EXPECT_EQ(reader.Object("nested").Path("depth"), "nested.depth");
}

TEST(JsonFileTest, MissingFieldsAndWrongTypesNameTheField) {
  const json value = json::parse(R"({"name": 7, "mass": "heavy", "id": 2.5, "big": 3000000000,
      "k": [1, "x", 3], "box": [1, 2.5, 3, 4], "axis": [0, 1], "list": {}, "nested": {"a": {}}})");
  const std::string file = "f.json";
  const JsonObjectReader reader(file, value);
  ExpectError([&] { reader.Get("colour"); }, file, "colour", "missing");
  ExpectError([&] { reader.String("name"); }, file, "name", "expected a string, got 7");
  ExpectError([&] { reader.Number("mass"); }, file, "mass", "expected a number");
  ExpectError([&] { reader.Integer("id"); }, file, "id", "expected an integer, got 2.5");
  ExpectError([&] { reader.Integer("big"); }, file, "big", "out of range");
  ExpectError([&] { reader.Numbers("k", 3); }, file, "k", "expected 3 numbers");
  ExpectError([&] { reader.Numbers("k", 2); }, file, "k", "expected 2 numbers");
  ExpectError([&] { reader.Integers("box", 4); }, file, "box", "expected 4 integers");
  ExpectError([&] { reader.Vector3("axis"); }, file, "axis", "expected [x, y, z]");
  ExpectError([&] { reader.Array("list"); }, file, "list", "expected an array");
  ExpectError([&] { reader.Object("name"); }, file, "name", "expected a JSON object");
  // Nested objects name the dotted path.
  ExpectError([&] { reader.Object("nested").Object("a").Number("b"); }, file, "nested.a.b",
              "missing");
  const JsonObjectReader element(file, value.at("nested"), "regions[2]");
  ExpectError([&] { element.String("name"); }, file, "regions[2].name", "missing");
  ExpectError([&] { element.Fail("", "bad region"); }, file, "regions[2]", "bad region");
  // The root must be an object.
  const json array = json::array({1, 2});
  ExpectError([&] { JsonObjectReader(file, array); }, file, "", "expected a JSON object");
}

}  // namespace
}  // namespace meshgrasp
