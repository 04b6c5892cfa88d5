#include "sim/background_worker.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

using explore::BackgroundWorker;

TEST(BackgroundWorker, RunsEveryJobInOrderOnItsOwnThread) {
  for (bool threaded : {false, true}) {
    std::vector<int> done;
    std::vector<std::thread::id> where;
    {
      BackgroundWorker w(threaded);
      for (int i = 0; i < 20; ++i)
        w.submit([&, i] {
          done.push_back(i);  // one job at a time: no lock needed
          where.push_back(std::this_thread::get_id());
        });
      w.wait();
      EXPECT_EQ(done.size(), 20u) << threaded;
    }
    for (int i = 0; i < 20; ++i) EXPECT_EQ(done[i], i);
    for (const auto& id : where) EXPECT_EQ(id == std::this_thread::get_id(), !threaded);
  }
}

TEST(BackgroundWorker, AJobsErrorComesBackAtTheNextSubmitOrWait) {
  for (bool threaded : {false, true}) {
    BackgroundWorker w(threaded);
    auto fail = [] { throw std::runtime_error("disk full"); };
    if (threaded) {
      w.submit(fail);  // handed over: its error is not known yet
      EXPECT_THROW(w.submit([] {}), std::runtime_error);
      w.submit(fail);
      try {
        w.wait();
        ADD_FAILURE() << "no error";
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "disk full");
      }
      EXPECT_NO_THROW(w.wait());  // reported once
    } else {
      EXPECT_THROW(w.submit(fail), std::runtime_error);  // inline: at once
      EXPECT_NO_THROW(w.wait());
    }
  }
}

TEST(BackgroundWorker, DestroyedWithAJobInHandFinishesIt) {
  bool finished = false;
  {
    BackgroundWorker w(true);
    w.submit([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      finished = true;
    });
  }
  EXPECT_TRUE(finished);
}
