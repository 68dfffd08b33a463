#include "icedrill/core/atomic_file.h"

#include <gtest/gtest.h>

#include "icedrill/core/error.h"
#include "support/cli.h"

using namespace icedrill::core;

TEST(AtomicFile, CommitWritesAndAbandonLeavesNothing) {
  auto dir = icedrill::testing::temp_dir("atomic");
  write_file_atomic(dir / "a.txt", "hello");
  EXPECT_EQ(read_text_file(dir / "a.txt"), "hello");
  {
    AtomicFile f(dir / "b.txt");
    f.stream() << "partial";
    // destroyed without commit (as when an exception unwinds)
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "b.txt"));
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no temporary left behind
  EXPECT_THROW(write_file_atomic(dir / "missing" / "c.txt", "x"), InputError);
  EXPECT_THROW(read_text_file(dir / "nope.txt"), InputError);
}

// Output paths are checked before anything is written: a file's folder must exist and the
// path must not be a folder; an output folder may not be a file and is made with its parents.
TEST(AtomicFile, OutputPathsAreCheckedBeforeWriting) {
  auto dir = icedrill::testing::temp_dir("atomic-paths");
  std::filesystem::create_directory(dir / "sub");
  write_file_atomic(dir / "file.txt", "x");
  EXPECT_NO_THROW(check_output_file(dir / "new.txt"));
  EXPECT_NO_THROW(check_output_file(dir / "file.txt"));  // an existing file is replaced
  EXPECT_THROW(check_output_file(dir / "sub"), InputError);
  EXPECT_THROW(check_output_file(dir / "missing" / "a.txt"), InputError);
  EXPECT_THROW(write_file_atomic(dir / "sub", "x"), InputError);
  EXPECT_TRUE(std::filesystem::is_directory(dir / "sub"));
  EXPECT_THROW(make_output_folder(dir / "file.txt"), InputError);
  EXPECT_THROW(make_output_folder(dir / "file.txt" / "below"), InputError);
  EXPECT_EQ(read_text_file(dir / "file.txt"), "x");
  make_output_folder(dir / "a" / "b");
  EXPECT_TRUE(std::filesystem::is_directory(dir / "a" / "b"));
  EXPECT_NO_THROW(make_output_folder(dir / "a" / "b"));  // an existing folder is accepted
  std::filesystem::remove_all(dir);
}
