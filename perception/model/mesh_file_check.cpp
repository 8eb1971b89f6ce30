#include "perception/model/mesh_file_check.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kHeaderLimit = 64 * 1024;

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string ReadPrefix(const std::string& path, std::size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open mesh file");
  std::string data(bytes, '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  data.resize(static_cast<std::size_t>(in.gcount()));
  return data;
}

[[noreturn]] void Refuse(const std::string& path, const std::string& field,
                         const std::string& message) {
  throw InputError(path, field, "mesh does not load: " + message);
}

// PLY's scalar types and their sizes in a binary body.
int PlyTypeSize(const std::string& type) {
  static const std::map<std::string, int> kSizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto found = kSizes.find(type);
  return found == kSizes.end() ? 0 : found->second;
}

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t min_bytes = 0;   // per element in a binary body (a list: its count only)
  std::uint64_t min_tokens = 0;  // per element in an ASCII body (a list: its count only)
  std::vector<std::string> properties;
};

void CheckPly(const std::string& path) {
  const std::uintmax_t size = fs::file_size(path);
  const std::string prefix = ReadPrefix(path, kHeaderLimit);
  std::size_t end = std::string::npos, pos = 0;
  std::vector<PlyElement> elements;
  std::string format;
  for (int line_number = 1; pos < prefix.size(); ++line_number) {
    const std::size_t newline = prefix.find('\n', pos);
    if (newline == std::string::npos) break;
    std::string line = prefix.substr(pos, newline - pos);
    pos = newline + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = "header line " + std::to_string(line_number);
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (line_number == 1) {
      if (keyword != "ply") Refuse(path, "header", "the first line is not 'ply'");
      continue;
    }
    if (keyword == "end_header") {
      end = pos;
      break;
    }
    if (keyword == "comment" || keyword == "obj_info" || keyword.empty()) continue;
    if (keyword == "format") {
      std::string version;
      words >> format >> version;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        Refuse(path, "format", where + ": unknown format '" + format + "'");
      }
    } else if (keyword == "element") {
      PlyElement element;
      std::string count;
      words >> element.name >> count;
      if (element.name.empty() || count.empty() || count.size() > 10 ||
          !std::all_of(count.begin(), count.end(),
                       [](unsigned char c) { return std::isdigit(c); }) ||
          std::stoull(count) > 0x7fffffffULL) {
        Refuse(path, "element " + element.name,
               where + ": element count '" + count + "' is not a whole number below 2^31");
      }
      element.count = std::stoull(count);
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty()) Refuse(path, "header", where + ": a property before any element");
      PlyElement& element = elements.back();
      std::string type, name;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> name;
        if (PlyTypeSize(count_type) == 0 || PlyTypeSize(item_type) == 0 || name.empty()) {
          Refuse(path, "element " + element.name,
                 where + ": list property types '" + count_type + " " + item_type + "' unknown");
        }
        element.min_bytes += PlyTypeSize(count_type);
        element.min_tokens += 1;
      } else {
        words >> name;
        if (PlyTypeSize(type) == 0 || name.empty()) {
          Refuse(path, "element " + element.name, where + ": property type '" + type + "' unknown");
        }
        element.min_bytes += PlyTypeSize(type);
        element.min_tokens += 1;
      }
      element.properties.push_back(name);
    } else {
      Refuse(path, "header", where + ": unknown keyword '" + keyword + "'");
    }
  }
  if (end == std::string::npos) {
    Refuse(path, "header",
           "no end_header line in the first " +
               std::to_string(std::min<std::uintmax_t>(size, kHeaderLimit)) +
               " bytes (cut inside the header?)");
  }
  if (format.empty()) Refuse(path, "format", "the header has no format line");
  const auto vertex = std::find_if(elements.begin(), elements.end(),
                                   [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) Refuse(path, "element vertex", "the header has no vertex element");
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(vertex->properties.begin(), vertex->properties.end(), axis) ==
        vertex->properties.end()) {
      Refuse(path, "element vertex", std::string("the vertex element has no '") + axis + "'");
    }
  }
  // What the body holds against what the counts need: values for an ASCII body (every scalar is
  // a token, every list at least its count), bytes for a binary one. Far less means a cut file,
  // which the importer would read past.
  const bool ascii = format == "ascii";
  std::uint64_t held = size - end;
  if (ascii) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(end));
    held = 0;
    bool in_token = false;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
      for (std::streamsize i = 0; i < in.gcount(); ++i) {
        const bool space = std::isspace(static_cast<unsigned char>(buffer[i])) != 0;
        if (!space && !in_token) ++held;
        in_token = !space;
      }
    }
  }
  std::uint64_t needed = 0;
  for (const PlyElement& element : elements) {
    needed += element.count * (ascii ? element.min_tokens : element.min_bytes);
    if (held < needed) {
      const char* unit = ascii ? " values" : " bytes";
      Refuse(path, "element " + element.name,
             std::to_string(element.count) + " " + element.name + " elements need at least " +
                 std::to_string(needed) + unit + " in all, the body holds " + std::to_string(held) +
                 " (a cut file?)");
    }
  }
}

void CheckStl(const std::string& path) {
  const std::uintmax_t size = fs::file_size(path);
  const std::string prefix = ReadPrefix(path, 1024);
  if (prefix.rfind("solid", 0) == 0 && prefix.find("facet") != std::string::npos) return;  // ASCII
  if (size < 84) Refuse(path, "header", "a binary STL needs its 84-byte header");
  std::uint32_t count = 0;  // little-endian
  for (int k = 3; k >= 0; --k) count = (count << 8) | static_cast<unsigned char>(prefix[80 + k]);
  const std::uint64_t needed = 84 + 50ULL * count;
  if (size < needed) {
    Refuse(path, "triangle count",
           "a binary STL of " + std::to_string(count) + " triangles needs " +
               std::to_string(needed) + " bytes, the file has " + std::to_string(size));
  }
}

void CheckObj(const std::string& path) {
  const std::string prefix = ReadPrefix(path, kHeaderLimit);
  if (prefix.find('\0') != std::string::npos)
    Refuse(path, "", "an OBJ file is text, this has NUL bytes");
}

}  // namespace

void CheckMeshFile(const std::string& path) {
  const std::string extension = Lower(fs::path(path).extension().string());
  if (extension == ".ply") {
    CheckPly(path);
  } else if (extension == ".stl") {
    CheckStl(path);
  } else if (extension == ".obj") {
    CheckObj(path);
  }
}

}  // namespace meshgrasp
