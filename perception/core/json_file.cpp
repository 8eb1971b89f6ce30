#include "perception/core/json_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "perception/core/error.h"

namespace meshgrasp {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool FitsInt(const json& value) {
  // An unsigned value beyond int64 would wrap through get<long long>: compare it unsigned.
  if (value.is_number_unsigned()) {
    return value.get<unsigned long long>() <=
           static_cast<unsigned long long>(std::numeric_limits<int>::max());
  }
  const long long number = value.get<long long>();
  return number >= std::numeric_limits<int>::min() && number <= std::numeric_limits<int>::max();
}

}  // namespace

json ReadJsonFile(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "", "file does not exist");
  if (fs::is_directory(path)) throw InputError(path, "", "is a folder, not a JSON file");
  std::ifstream stream(path);
  if (!stream) throw InputError(path, "", "cannot be opened for reading");
  try {
    return json::parse(stream);
  } catch (const json::exception& error) {
    throw InputError(path, "", std::string("not valid JSON: ") + error.what());
  }
}

JsonObjectReader::JsonObjectReader(std::string file, const json& object, std::string path)
    : file_(std::move(file)), object_(&object), path_(std::move(path)) {
  if (!object_->is_object()) Fail("", "expected a JSON object");
}

bool JsonObjectReader::Has(const std::string& key) const { return object_->contains(key); }

const json& JsonObjectReader::Get(const std::string& key) const {
  if (!object_->contains(key)) Fail(key, "missing");
  return object_->at(key);
}

std::string JsonObjectReader::String(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_string()) Fail(key, "expected a string, got " + value.dump());
  return value.get<std::string>();
}

bool JsonObjectReader::Bool(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_boolean()) Fail(key, "expected true or false, got " + value.dump());
  return value.get<bool>();
}

double JsonObjectReader::Number(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_number()) Fail(key, "expected a number, got " + value.dump());
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(key, "not finite");
  return number;
}

int JsonObjectReader::Integer(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_number_integer()) Fail(key, "expected an integer, got " + value.dump());
  if (!FitsInt(value)) Fail(key, "integer out of range: " + value.dump());
  return value.get<int>();
}

std::vector<double> JsonObjectReader::Numbers(const std::string& key, std::size_t count) const {
  const json& value = Get(key);
  const std::string expected = "expected " + std::to_string(count) + " numbers, got ";
  if (!value.is_array() || value.size() != count) Fail(key, expected + value.dump());
  std::vector<double> numbers;
  for (const json& element : value) {
    if (!element.is_number()) Fail(key, expected + value.dump());
    numbers.push_back(element.get<double>());
    if (!std::isfinite(numbers.back())) Fail(key, "not finite");
  }
  return numbers;
}

std::vector<int> JsonObjectReader::Integers(const std::string& key, std::size_t count) const {
  const json& value = Get(key);
  const std::string expected = "expected " + std::to_string(count) + " integers, got ";
  if (!value.is_array() || value.size() != count) Fail(key, expected + value.dump());
  std::vector<int> integers;
  for (const json& element : value) {
    if (!element.is_number_integer() || !FitsInt(element)) Fail(key, expected + value.dump());
    integers.push_back(element.get<int>());
  }
  return integers;
}

Eigen::Vector3d JsonObjectReader::Vector3(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_array() || value.size() != 3) Fail(key, "expected [x, y, z], got " + value.dump());
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!value[i].is_number()) Fail(key, "expected numbers, got " + value.dump());
    v[i] = value[i].get<double>();
    if (!std::isfinite(v[i])) Fail(key, "not finite");
  }
  return v;
}

const json& JsonObjectReader::Array(const std::string& key) const {
  const json& value = Get(key);
  if (!value.is_array()) Fail(key, "expected an array, got " + value.dump());
  return value;
}

JsonObjectReader JsonObjectReader::Object(const std::string& key) const {
  return JsonObjectReader(file_, Get(key), Path(key));
}

std::string JsonObjectReader::Path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonObjectReader::Fail(const std::string& key, const std::string& message) const {
  throw InputError(file_, key.empty() ? path_ : Path(key), message);
}

}  // namespace meshgrasp
