#include "detector/task_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

using explore::TaskPool;

TEST(TaskPool, EveryPartRunsOncePerCallThePoolsThreadsReused) {
  for (int threads : {1, 2, 5}) {
    TaskPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    std::vector<std::atomic<int>> count(threads);
    std::vector<std::thread::id> ids(threads);
    for (int call = 0; call < 200; ++call)
      pool.run([&](int k) {
        ++count[k];
        ids[k] = std::this_thread::get_id();
      });
    for (int k = 0; k < threads; ++k) EXPECT_EQ(count[k].load(), 200) << k;
    EXPECT_EQ(ids[0], std::this_thread::get_id());  // part 0 is the caller's
    for (int k = 1; k < threads; ++k) EXPECT_NE(ids[k], std::this_thread::get_id());
  }
}

TEST(TaskPool, AnExceptionInAnyPartReachesTheCallerAndThePoolGoesOn) {
  TaskPool pool(3);
  for (int bad : {0, 2}) {
    EXPECT_THROW(pool.run([&](int k) {
      if (k == bad) throw std::runtime_error("part failed");
    }),
                 std::runtime_error);
    std::atomic<int> n{0};
    pool.run([&](int) { ++n; });
    EXPECT_EQ(n.load(), 3);
  }
}
