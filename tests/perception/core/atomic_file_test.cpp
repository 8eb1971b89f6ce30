// Atomic file writes (atomic_file.h): the target is written whole or left as it was, and no
// temporary stays behind.
#include "perception/core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The folder's entries (names), to see that nothing else was left there.
std::vector<std::string> Entries(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFileTest, TemporaryIsBesideTheTarget) {
  EXPECT_EQ(TemporaryPathFor("out/camera.json"), "out/camera.json.tmp");
  EXPECT_EQ(TemporaryPathFor("out/depth.png", ".png"), "out/depth.png.tmp.png");
}

TEST(AtomicFileTest, WritesAndReplacesText) {
  testing::TempDir dir;
  const std::string path = dir.File("a.json");
  WriteTextFileAtomically(path, "first\n");
  EXPECT_EQ(ReadText(path), "first\n");
  WriteTextFileAtomically(path, "second");
  EXPECT_EQ(ReadText(path), "second");
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"a.json"}));
}

TEST(AtomicFileTest, WriterGetsTheTemporaryWithItsExtension) {
  testing::TempDir dir;
  const std::string path = dir.File("image.png");
  std::string seen;
  WriteFileAtomically(
      path,
      [&](const std::string& temporary) {
        seen = temporary;
        std::ofstream(temporary) << "pixels";
        EXPECT_FALSE(fs::exists(path));  // the target appears only when complete
      },
      ".png");
  EXPECT_EQ(seen, dir.File("image.png.tmp.png"));
  EXPECT_EQ(ReadText(path), "pixels");
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"image.png"}));
}

// A writer that fails half way: its exception passes through, the temporary is removed and the
// old target is untouched.
TEST(AtomicFileTest, FailedWriterLeavesTheOldFile) {
  testing::TempDir dir;
  const std::string path = dir.Write("a.txt", "old");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& temporary) {
                                     std::ofstream(temporary) << "half";
                                     throw InputError(temporary, "", "disk full");
                                   }),
               InputError);
  EXPECT_EQ(ReadText(path), "old");
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"a.txt"}));
  // A writer that writes nothing is a failure too.
  try {
    WriteFileAtomically(path, [](const std::string&) {});
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path);
  }
  EXPECT_EQ(ReadText(path), "old");
}

TEST(AtomicFileTest, UnwritableFolderLeavesNoFile) {
  testing::TempDir dir;
  // A folder that does not exist, and one that is a file.
  for (const std::string& path : {dir.File("missing/sub/a.json"), dir.Write("plain", "x") + "/a"}) {
    try {
      WriteTextFileAtomically(path, "text");
      FAIL() << path;
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), path) << error.what();
      EXPECT_NE(std::string(error.what()).find("cannot be opened"), std::string::npos)
          << error.what();
    }
  }
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"plain"}));
}

// The rename fails when the target is a non-empty folder: the folder stays, the temporary goes.
TEST(AtomicFileTest, FailedRenameRemovesTheTemporary) {
  testing::TempDir dir;
  const std::string path = dir.File("target");
  dir.Write("target/inside.txt", "x");
  try {
    WriteTextFileAtomically(path, "text");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path);
    EXPECT_NE(std::string(error.what()).find("cannot be replaced"), std::string::npos)
        << error.what();
  }
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_EQ(Entries(dir.path()), (std::vector<std::string>{"target"}));
}

}  // namespace
}  // namespace meshgrasp
