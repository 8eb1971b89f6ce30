#pragma once
// Files written whole or not at all: each writer writes a temporary file beside its target and
// renames it over the target (a rename within one folder is atomic on POSIX file systems), so a
// failure or a crash leaves the old file or none, never a half-written one.

#include <functional>
#include <string>

namespace meshgrasp {

/// The temporary a write of `path` goes through: `path` + ".tmp" + `extension`, in the target's
/// folder. With no extension ("camera.json.tmp") a leftover is not taken for a file of the
/// target's type by a reader that lists a folder; writers that choose the format by the name's
/// extension (OpenCV, assimp) give one (".png": "depth.png.tmp.png").
std::string TemporaryPathFor(const std::string& path, const std::string& extension = "");

/// Writes `path` atomically: `write(temporary)` writes the whole file at the temporary path it is
/// given (TemporaryPathFor(path, temporary_extension)), which is then renamed over `path`. When
/// `write` throws, writes nothing, or the rename fails, the temporary is removed, `path` is left
/// as it was, and an InputError naming `path` is thrown (an exception from `write` passes through
/// unchanged).
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temporary)>& write,
                         const std::string& temporary_extension = "");

/// Writes `text` to `path` atomically (WriteFileAtomically). Throws InputError naming `path` when
/// it cannot be written (a missing or unwritable folder, a full disk).
void WriteTextFileAtomically(const std::string& path, const std::string& text);

}  // namespace meshgrasp
