#pragma once
// JSON input files under the project's failure policy: every error is an InputError naming the
// file and the field's path within it ("grasp_regions[2].name"), so a user can see what to fix.
// nlohmann::json is the one third-party type here: the files are JSON, and its forward
// declarations keep this header light.

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace meshgrasp {

/// Parses the JSON file at `path`. Throws InputError naming the file when it does not exist, is a
/// folder, cannot be opened, or is not valid JSON (with the parser's explanation).
nlohmann::json ReadJsonFile(const std::string& path);

/// Typed access to the fields of one JSON object read from `file`. Each getter throws InputError
/// naming the file and the field's path for a missing field or a value of the wrong type.
class JsonObjectReader {
 public:
  /// `object` must outlive the reader. `path` is where it sits in its file: "" for the root,
  /// "symmetry", "grasp_regions[2]". Throws InputError when `object` is not a JSON object.
  JsonObjectReader(std::string file, const nlohmann::json& object, std::string path = "");

  bool Has(const std::string& key) const;
  /// The field's value, of any type.
  const nlohmann::json& Get(const std::string& key) const;
  std::string String(const std::string& key) const;
  bool Bool(const std::string& key) const;
  /// A finite number (integer or not).
  double Number(const std::string& key) const;
  /// An integer that fits an int.
  int Integer(const std::string& key) const;
  /// An array of exactly `count` finite numbers.
  std::vector<double> Numbers(const std::string& key, std::size_t count) const;
  /// An array of exactly `count` integers.
  std::vector<int> Integers(const std::string& key, std::size_t count) const;
  /// An array [x, y, z] of finite numbers.
  Eigen::Vector3d Vector3(const std::string& key) const;
  /// An array (its elements unchecked).
  const nlohmann::json& Array(const std::string& key) const;
  /// A field that is itself an object, read with its path ("symmetry.axis").
  JsonObjectReader Object(const std::string& key) const;

  /// The path of a field of this object as errors name it ("grasp_regions[2].name").
  std::string Path(const std::string& key) const;
  const std::string& file() const { return file_; }
  /// Throws InputError naming the file and the field (the object itself for an empty key).
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

 private:
  std::string file_;
  const nlohmann::json* object_;
  std::string path_;
};

}  // namespace meshgrasp
