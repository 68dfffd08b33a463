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
