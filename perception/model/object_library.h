#pragma once
// The model library: the paper's Models = {<model_i, gp_i>} (Eq. 1), one annotation file per
// object in one or more directories.

#include <string>
#include <vector>

#include "perception/model/object_model.h"

namespace meshgrasp {

class ObjectLibrary {
 public:
  ObjectLibrary() = default;
  explicit ObjectLibrary(std::vector<ObjectModel> objects);

  const std::vector<ObjectModel>& objects() const { return objects_; }
  /// The object called `name`, or nullptr.
  const ObjectModel* Find(const std::string& name) const;
  /// The object with class id `class_id`, or nullptr.
  const ObjectModel* FindClass(int class_id) const;
  /// Like Find, but throws InputError naming `field` (e.g. "--object") and the known names.
  const ObjectModel& Get(const std::string& name, const std::string& field) const;

 private:
  std::vector<ObjectModel> objects_;  // sorted by class id
};

/// The built-in model library folder: $MESHGRASP_OBJECTS_DIR if set, else the source tree's
/// scenes/objects.
std::string DefaultObjectsDirectory();

/// Loads every `*.json` annotation of each directory (in name order). Throws InputError for a
/// directory that does not exist, a directory without annotations, any object that fails to load
/// (see LoadObjectModel), or two objects sharing a name or a class id.
ObjectLibrary LoadObjectLibrary(const std::vector<std::string>& directories,
                                const ObjectLoadOptions& options = {});

/// The built-in library plus the user's directories (what `--objects DIR` adds).
ObjectLibrary LoadDefaultObjectLibrary(const std::vector<std::string>& extra_directories = {},
                                       const ObjectLoadOptions& options = {});

}  // namespace meshgrasp
