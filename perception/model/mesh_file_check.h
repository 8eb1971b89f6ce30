#pragma once
// Sanity checks of a mesh file before assimp sees it: what a well-formed file of its format must
// hold, measured against the file's size. They refuse quickly and by name what would otherwise
// abort or stall the importer (Debian's assimp is built with assertions; a PLY cut inside its
// header stalls it). LoadMesh runs them, then imports in a child process with limits.

#include <string>

namespace meshgrasp {

/// Checks the file by its extension: PLY (the header: its first line, format, elements with
/// whole counts, known property types, `end_header` within the first 64 KiB, and the body large
/// enough for the counts: bytes for a binary body, lines for an ASCII one), STL (a binary file's
/// size against its triangle count), OBJ (text, not binary). Other formats pass unchecked. Throws
/// InputError naming `path` and the field at fault ("header", "format", "element vertex", ...).
void CheckMeshFile(const std::string& path);

}  // namespace meshgrasp
