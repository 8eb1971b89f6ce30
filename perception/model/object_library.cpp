#include "perception/model/object_library.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "perception/core/error.h"

namespace meshgrasp {

namespace fs = std::filesystem;

ObjectLibrary::ObjectLibrary(std::vector<ObjectModel> objects) : objects_(std::move(objects)) {
  std::stable_sort(
      objects_.begin(), objects_.end(),
      [](const ObjectModel& a, const ObjectModel& b) { return a.class_id < b.class_id; });
  for (size_t i = 0; i < objects_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (objects_[i].name == objects_[j].name) {
        throw InputError(objects_[i].annotation_path, "name",
                         "object name '" + objects_[i].name + "' is already used by " +
                             objects_[j].annotation_path);
      }
      if (objects_[i].class_id == objects_[j].class_id) {
        throw InputError(objects_[i].annotation_path, "class_id",
                         "class id " + std::to_string(objects_[i].class_id) +
                             " is already used by " + objects_[j].annotation_path);
      }
    }
  }
}

const ObjectModel* ObjectLibrary::Find(const std::string& name) const {
  for (const ObjectModel& object : objects_) {
    if (object.name == name) return &object;
  }
  return nullptr;
}

const ObjectModel* ObjectLibrary::FindClass(int class_id) const {
  for (const ObjectModel& object : objects_) {
    if (object.class_id == class_id) return &object;
  }
  return nullptr;
}

const ObjectModel& ObjectLibrary::Get(const std::string& name, const std::string& field) const {
  if (const ObjectModel* object = Find(name)) return *object;
  std::string known;
  for (const ObjectModel& object : objects_) known += (known.empty() ? "" : ", ") + object.name;
  throw InputError("", field, "no object called '" + name + "' (known: " + known + ")");
}

std::string DefaultObjectsDirectory() {
  if (const char* directory = std::getenv("MESHGRASP_OBJECTS_DIR")) {
    if (*directory != '\0') return directory;
  }
  return MESHGRASP_DEFAULT_OBJECTS_DIR;
}

ObjectLibrary LoadObjectLibrary(const std::vector<std::string>& directories,
                                const ObjectLoadOptions& options) {
  std::vector<ObjectModel> objects;
  for (const std::string& directory : directories) {
    if (!fs::exists(directory)) throw InputError(directory, "", "objects directory does not exist");
    if (!fs::is_directory(directory)) throw InputError(directory, "", "is not a directory");
    std::vector<fs::path> annotations;
    for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
      if (entry.is_regular_file() && entry.path().extension() == ".json") {
        annotations.push_back(entry.path());
      }
    }
    if (annotations.empty()) {
      throw InputError(directory, "", "no object annotations (*.json) in this directory");
    }
    std::sort(annotations.begin(), annotations.end());
    for (const fs::path& annotation : annotations) {
      objects.push_back(LoadObjectModel(annotation.string(), options));
    }
  }
  return ObjectLibrary(std::move(objects));
}

ObjectLibrary LoadDefaultObjectLibrary(const std::vector<std::string>& extra_directories,
                                       const ObjectLoadOptions& options) {
  std::vector<std::string> directories{DefaultObjectsDirectory()};
  directories.insert(directories.end(), extra_directories.begin(), extra_directories.end());
  return LoadObjectLibrary(directories, options);
}

}  // namespace meshgrasp
