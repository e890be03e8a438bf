#include "whirl/learner/robot_pool.h"

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace whirl::learner {
namespace {

// A robot for the dealer's tests: the pool only calls ReportedPositions (to probe a lost robot);
// the jobs are the test's. `probe_failures` probes throw before it answers again.
class ProbedRobot : public twin::Robot {
 public:
  std::string name() const override { return "probed"; }
  twin::RobotVideo Execute(const twin::ScreenedTrajectory&, std::uint64_t) override {
    throw std::logic_error("the pool never executes");
  }
  std::optional<Eigen::VectorXd> ReportedPositions() override {
    ++probes;
    if (probe_failures.load() > 0) {
      --probe_failures;
      throw twin::RobotUnavailable("not answering");
    }
    return std::nullopt;
  }
  std::atomic<int> probes{0};
  std::atomic<int> probe_failures{0};
};

RobotPoolOptions Fast() {
  RobotPoolOptions o;
  o.wait_s = 5.0;
  o.probe_period_s = 0.01;
  return o;
}

// What ran where: (task, job) → the robots that completed it.
struct Ledger {
  std::mutex mutex;
  std::map<std::pair<int, int>, std::vector<std::string>> done;
  int running = 0, most_running = 0;
  void Begin() {
    std::lock_guard<std::mutex> lock(mutex);
    most_running = std::max(most_running, ++running);
  }
  void End(int t, int j, const std::string& robot) {
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    done[{t, j}].push_back(robot);
  }
};

void Pause() { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }

TEST(RobotPool, RobotsOfDifferentTasksRunAtOnceAndEveryJobRunsOnce) {
  ProbedRobot a, b;
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"door"}}}, Fast());
  Ledger ledger;
  pool.Deal({"drawer", "door"}, {5, 4}, [&](int t, int j, const PooledRobot& r) {
    ledger.Begin();
    Pause();
    EXPECT_EQ(r.tasks[0], t == 0 ? "drawer" : "door");
    ledger.End(t, j, r.name);
  });
  EXPECT_EQ(ledger.done.size(), 9u);
  for (const auto& [job, robots] : ledger.done) EXPECT_EQ(robots.size(), 1u) << job.first << "/" << job.second;
  EXPECT_EQ(ledger.most_running, 2);
  EXPECT_EQ(a.probes.load(), 0);
}

TEST(RobotPool, ALostRobotsJobIsDealtAgainWhenItIsBackAndTheOtherTasksGoOn) {
  ProbedRobot a, b;
  a.probe_failures = 10;  // lost for ten probes
  std::vector<std::string> lines;
  std::mutex lines_mutex;
  RobotPoolOptions o = Fast();
  o.log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(lines_mutex);
    lines.push_back(line);
  };
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"door"}}}, o);
  Ledger ledger;
  std::atomic<bool> lost_once{false};
  std::atomic<int> door_during_outage{0};
  std::atomic<bool> outage{false};
  pool.Deal({"drawer", "door"}, {4, 6}, [&](int t, int j, const PooledRobot& r) {
    if (t == 0 && j == 1 && !lost_once.exchange(true)) {
      outage = true;
      throw twin::RobotUnavailable("link lost");
    }
    if (t == 0) outage = false;
    if (t == 1 && outage) ++door_during_outage;
    Pause();
    ledger.End(t, j, r.name);
  });
  EXPECT_EQ(ledger.done.size(), 10u);
  for (const auto& [job, robots] : ledger.done) EXPECT_EQ(robots.size(), 1u);
  EXPECT_EQ(a.probes.load(), 11);  // ten failures, then it answers
  EXPECT_GT(door_during_outage.load(), 0) << "the door's robot waited for the drawer's";
  EXPECT_FALSE(pool.lost(0));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("robot a lost during task 'drawer' sample 1 (link lost)"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("robot a answers again"), std::string::npos) << lines[1];
}

TEST(RobotPool, AnotherRobotOfTheKitchenTakesALostRobotsJobs) {
  ProbedRobot a, b;
  a.probe_failures = 1000000;  // lost for good
  RobotPoolOptions o = Fast();
  o.wait_s = 0.2;
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"drawer"}}}, o);
  Ledger ledger;
  pool.Deal({"drawer"}, {6}, [&](int t, int j, const PooledRobot& r) {
    if (r.name == "a" && j >= 1) throw twin::RobotUnavailable("link lost");
    Pause();
    ledger.End(t, j, r.name);
  });
  EXPECT_EQ(ledger.done.size(), 6u);
  for (const auto& [job, robots] : ledger.done) EXPECT_EQ(robots.size(), 1u);
  EXPECT_TRUE(pool.lost(0));
  // The next iteration: the lost robot is probed before it gets a job, and b runs them all.
  Ledger next;
  pool.Deal({"drawer"}, {3}, [&](int t, int j, const PooledRobot& r) { next.End(t, j, r.name); });
  for (const auto& [job, robots] : next.done) EXPECT_EQ(robots, std::vector<std::string>{"b"});
}

TEST(RobotPool, WhenEveryRobotOfATaskStaysLostTheDealStopsNamingTheTask) {
  ProbedRobot a, b;
  a.probe_failures = 1000000;
  RobotPoolOptions o = Fast();
  o.wait_s = 0.1;
  RobotPool pool({{"tcp://stretch-1:4710", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"door"}}}, o);
  Ledger ledger;
  try {
    pool.Deal({"drawer", "door"}, {3, 3}, [&](int t, int j, const PooledRobot& r) {
      if (t == 0) throw twin::RobotUnavailable("link lost");
      ledger.End(t, j, r.name);
    });
    FAIL() << "no throw";
  } catch (const twin::RobotUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("no robot of task 'drawer' answered for 0 s (robot tcp://stretch-1:4710: not answering)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(pool.lost(0));
}

// Robot a is lost at once and stays lost; b takes its job, and is lost on it in turn. a, with
// nothing queued for a moment, must not leave the deal: the job comes back to the queue, nobody
// can run it, and the deal stops instead of returning with a job never run.
TEST(RobotPool, WhenTheLastRobotOfATaskIsLostTooTheDealStops) {
  ProbedRobot a, b;
  a.probe_failures = 1000000;
  RobotPoolOptions o = Fast();
  o.wait_s = 0.3;
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"drawer"}}}, o);
  std::atomic<int> b_jobs{0};
  std::atomic<bool> done_ok{false};
  EXPECT_THROW(
      {
        pool.Deal({"drawer"}, {2}, [&](int, int, const PooledRobot& r) {
          if (r.name == "a") throw twin::RobotUnavailable("link lost");
          if (++b_jobs == 1) {
            Pause();
            Pause();
            return;
          }
          b.probe_failures = 1000000;
          Pause();  // long enough for a's probes to find nothing queued
          Pause();
          throw twin::RobotUnavailable("link lost too");
        });
        done_ok = true;
      },
      twin::RobotUnavailable);
  EXPECT_FALSE(done_ok.load());
  EXPECT_EQ(b_jobs.load(), 2);
}

TEST(RobotPool, AJobsOtherErrorStopsTheDealAfterTheJobsUnderWay) {
  ProbedRobot a, b;
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}, {"b", &b, nullptr, {"door"}}}, Fast());
  std::atomic<int> door_jobs{0};
  EXPECT_THROW(pool.Deal({"drawer", "door"}, {3, 100},
                         [&](int t, int, const PooledRobot&) {
                           if (t == 0) throw std::runtime_error("cost failed");
                           ++door_jobs;
                           Pause();
                         }),
               std::runtime_error);
  EXPECT_LT(door_jobs.load(), 100);
  // A start posture the screen rejects is not a lost robot: it is not probed nor dealt again.
  int calls = 0;
  EXPECT_THROW(pool.Deal({"drawer"}, {3},
                         [&](int, int, const PooledRobot&) {
                           ++calls;
                           throw twin::StartPostureRejected("the start posture fails the screen");
                         }),
               twin::StartPostureRejected);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(a.probes.load(), 0);
}

TEST(RobotPool, BadPoolsAndTasksWithoutRobotsAreRefused) {
  ProbedRobot a;
  EXPECT_THROW(RobotPool({}), std::invalid_argument);
  EXPECT_THROW(RobotPool({{"a", nullptr, nullptr, {"drawer"}}}), std::invalid_argument);
  EXPECT_THROW(RobotPool({{"a", &a, nullptr, {}}}), std::invalid_argument);
  RobotPoolOptions o;
  o.probe_period_s = 0;
  EXPECT_THROW(RobotPool({{"a", &a, nullptr, {"drawer"}}}, o), std::invalid_argument);
  RobotPool pool({{"a", &a, nullptr, {"drawer"}}}, Fast());
  try {
    pool.Deal({"drawer", "door"}, {1, 1}, [](int, int, const PooledRobot&) {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("task 'door' has samples to run and no robot serves it"), std::string::npos);
  }
  // A task with no samples needs no robot.
  int calls = 0;
  pool.Deal({"drawer", "door"}, {2, 0}, [&](int, int, const PooledRobot&) { ++calls; });
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace whirl::learner
