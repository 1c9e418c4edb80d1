// One owner per results folder: a second claimant is refused with the
// holder's pid, and the folder is free again once the holder is gone.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <algorithm>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

TEST(FolderLock, SecondClaimantIsRefusedWithTheHolderNamed) {
  TempDir dir;
  std::optional<FolderLock> first(std::in_place, dir.file("results"), "test holder");
  EXPECT_THROW_WITH(FolderLock(dir.file("results"), "second"), InputError, "results",
                    "is in use by pid " + std::to_string(getpid()), "test holder");
  first.reset();
  EXPECT_NO_THROW(FolderLock(dir.file("results"), "third"));
}

TEST(FolderLock, AnotherProcessIsRefusedAndAKilledHolderFreesTheFolder) {
  TempDir dir;
  const std::string folder = dir.file("results");
  std::optional<FolderLock> mine(std::in_place, folder, "parent");
  const pid_t child = fork();
  if (child == 0) {
    try {
      FolderLock theirs(folder, "child");
      _exit(0);
    } catch (const InputError&) {
      _exit(3);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_EQ(WEXITSTATUS(status), 3);  // refused while we hold it
  mine.reset();
  // A holder killed without any cleanup: the kernel drops its lock.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t holder = fork();
  if (holder == 0) {
    FolderLock held(folder, "killed");
    const char one = 1;
    if (write(ready[1], &one, 1) != 1) _exit(4);
    pause();
    _exit(0);
  }
  char got = 0;
  ASSERT_EQ(read(ready[0], &got, 1), 1);  // the child holds the lock now
  EXPECT_THROW_WITH(FolderLock(folder, "while held"), InputError, "killed");
  kill(holder, SIGKILL);
  waitpid(holder, &status, 0);
  EXPECT_NO_THROW(FolderLock(folder, "after the kill"));
  close(ready[0]);
  close(ready[1]);
}

TEST(FolderLock, SharedHoldersCoexistAndExcludeAnOwner) {
  TempDir dir;
  const auto shared = FolderLock::Mode::kShared;
  std::optional<FolderLock> job1(std::in_place, dir.file("results"), "job 1", shared);
  EXPECT_NO_THROW(FolderLock(dir.file("results"), "job 2", shared));  // the jobs of one list
  EXPECT_THROW_WITH(FolderLock(dir.file("results"), "a whole reproduction"), InputError, "is in use by");
  job1.reset();
  std::optional<FolderLock> owner(std::in_place, dir.file("results"), "owner");
  EXPECT_THROW_WITH(FolderLock(dir.file("results"), "job 3", shared), InputError, "is in use by", "owner");
}

TEST(FileLock, SerialisesThreadsOnOnePath) {
  TempDir dir;
  const std::string path = dir.file("data.lock");
  int inside = 0, most = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 50; ++i) {
        const FileLock held(path);
        most = std::max(most, ++inside);
        std::this_thread::yield();
        --inside;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(most, 1);
}

}  // namespace
}  // namespace stablebc
