#include "whirl/learner/robot_pool.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

namespace whirl::learner {

bool RobotPoolOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (!(wait_s >= 0.0 && std::isfinite(wait_s))) return fail("wait_s must be finite and >= 0");
  if (!(probe_period_s > 0.0 && std::isfinite(probe_period_s))) return fail("probe_period_s must be > 0");
  return true;
}

// One Deal's state, guarded by `mutex`.
struct RobotPool::DealState {
  const std::vector<std::string>& tasks;
  const std::function<void(int, int, const PooledRobot&)>& run;
  std::vector<std::vector<int>> served;     // per robot: the Deal's task indices it serves
  std::vector<std::vector<int>> robots_of;  // per task: the robots that serve it
  std::vector<std::deque<int>> queue;       // per task: its jobs not yet run
  std::vector<int> in_flight;               // per task: its jobs running now
  std::vector<char> gave_up;                // per robot: lost for wait_s in this Deal
  std::vector<std::string> last_error;      // per robot
  std::exception_ptr error;                 // the first failure; set: no more jobs are dealt
  std::mutex mutex;
  std::condition_variable changed;

  bool Queued(int r) const {
    return std::any_of(served[r].begin(), served[r].end(), [&](int t) { return !queue[t].empty(); });
  }
  bool Running(int r) const {
    return std::any_of(served[r].begin(), served[r].end(), [&](int t) { return in_flight[t] > 0; });
  }
  int NextTask(int r) const {
    for (int t : served[r]) {
      if (!queue[t].empty()) return t;
    }
    return -1;
  }
  void Fail(std::exception_ptr e) {
    if (!error) error = std::move(e);
    changed.notify_all();
  }
};

RobotPool::RobotPool(std::vector<PooledRobot> robots, const RobotPoolOptions& options)
    : robots_(std::move(robots)), options_(options), lost_(robots_.size(), 0) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("robot pool: " + why);
  if (robots_.empty()) throw std::invalid_argument("robot pool: no robots");
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    const std::string where = "robot pool: robot " + std::to_string(r) + " (" + robots_[r].name + "): ";
    if (robots_[r].robot == nullptr) throw std::invalid_argument(where + "no robot");
    if (robots_[r].tasks.empty()) throw std::invalid_argument(where + "serves no task");
  }
}

RobotPool::~RobotPool() = default;

bool RobotPool::lost(int r) const { return lost_.at(static_cast<std::size_t>(r)) != 0; }

// Probes lost robot r until it answers (kBack), its tasks have nothing queued or the Deal fails
// (kNoWork), or wait_s has passed (kGaveUp).
RobotPool::ProbeResult RobotPool::Probe(DealState& d, int r) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  ProbeResult result = ProbeResult::kGaveUp;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(d.mutex);
      if (d.error || !d.Queued(r)) {
        result = ProbeResult::kNoWork;
        break;
      }
    }
    try {
      robots_[r].robot->ReportedPositions();
      result = ProbeResult::kBack;
      break;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(d.mutex);
      d.last_error[r] = e.what();
    }
    if (elapsed() >= options_.wait_s) break;
    std::unique_lock<std::mutex> lock(d.mutex);
    d.changed.wait_for(lock, std::chrono::duration<double>(options_.probe_period_s));
  }
  std::lock_guard<std::mutex> lock(d.mutex);
  const std::string name = "robot " + robots_[r].name;
  if (result == ProbeResult::kBack) {
    lost_[r] = 0;
    if (options_.log) options_.log(name + " answers again after " + std::to_string(std::lround(elapsed())) + " s");
  }
  if (result == ProbeResult::kGaveUp) {
    d.gave_up[r] = 1;
    if (options_.log) {
      options_.log(name + " has not answered for " + std::to_string(std::lround(elapsed())) + " s; given up");
    }
    for (int t : d.served[r]) {
      const bool none = std::all_of(d.robots_of[t].begin(), d.robots_of[t].end(), [&](int o) { return d.gave_up[o] != 0; });
      if (!d.queue[t].empty() && none) {
        d.Fail(std::make_exception_ptr(twin::RobotUnavailable(
            "no robot of task '" + d.tasks[t] + "' answered for " + std::to_string(std::lround(options_.wait_s)) +
            " s (" + name + ": " + d.last_error[r] + ")")));
      }
    }
  }
  d.changed.notify_all();
  return result;
}

void RobotPool::Worker(DealState& d, int r) {
  const PooledRobot& robot = robots_[r];
  std::unique_lock<std::mutex> lock(d.mutex);
  while (!d.error) {
    if (lost_[r] != 0) {
      if (!d.Queued(r)) {
        // A job of its tasks under way elsewhere may come back to the queue: wait, don't leave.
        if (!d.Running(r)) return;
        d.changed.wait(lock);
        continue;
      }
      lock.unlock();
      const ProbeResult probed = Probe(d, r);
      lock.lock();
      if (probed == ProbeResult::kGaveUp) return;
      continue;
    }
    const int t = d.NextTask(r);
    if (t < 0) {
      if (!d.Running(r)) return;  // nothing queued, nothing that could come back: done
      d.changed.wait(lock);
      continue;
    }
    const int job = d.queue[t].front();
    d.queue[t].pop_front();
    ++d.in_flight[t];
    lock.unlock();
    std::exception_ptr failure;
    std::optional<std::string> lost_why;
    try {
      d.run(t, job, robot);
    } catch (const twin::StartPostureRejected&) {
      failure = std::current_exception();
    } catch (const twin::RobotUnavailable& e) {
      lost_why = e.what();
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    --d.in_flight[t];
    if (failure) {
      d.Fail(failure);
    } else if (lost_why) {
      d.queue[t].push_front(job);  // dealt again, first of its task
      lost_[r] = 1;
      if (options_.log) {
        options_.log("robot " + robot.name + " lost during task '" + d.tasks[t] + "' sample " +
                     std::to_string(job) + " (" + *lost_why + "): the sample is dealt again; its tasks wait, the others go on");
      }
    }
    d.changed.notify_all();
  }
}

void RobotPool::Deal(const std::vector<std::string>& tasks, const std::vector<int>& jobs,
                     const std::function<void(int, int, const PooledRobot&)>& run) {
  if (jobs.size() != tasks.size()) throw std::invalid_argument("robot pool: one job count per task");
  DealState d{tasks, run, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  const std::size_t R = robots_.size(), T = tasks.size();
  d.served.resize(R);
  d.robots_of.resize(T);
  d.queue.resize(T);
  d.in_flight.assign(T, 0);
  d.gave_up.assign(R, 0);
  d.last_error.resize(R);
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t r = 0; r < R; ++r) {
      const auto& served = robots_[r].tasks;
      if (std::find(served.begin(), served.end(), tasks[t]) != served.end()) {
        d.served[r].push_back(static_cast<int>(t));
        d.robots_of[t].push_back(static_cast<int>(r));
      }
    }
    if (jobs[t] > 0 && d.robots_of[t].empty()) {
      throw std::invalid_argument("robot pool: task '" + tasks[t] + "' has samples to run and no robot serves it");
    }
    for (int j = 0; j < jobs[t]; ++j) d.queue[t].push_back(j);
  }
  std::vector<std::thread> workers;
  for (std::size_t r = 0; r < R; ++r) {
    if (!d.served[r].empty()) workers.emplace_back([this, &d, r] { Worker(d, static_cast<int>(r)); });
  }
  for (std::thread& w : workers) w.join();
  if (d.error) std::rethrow_exception(d.error);
  // Every worker gone with jobs left (their robots given up one by one): never a silent gap.
  for (std::size_t t = 0; t < T; ++t) {
    if (!d.queue[t].empty()) {
      throw twin::RobotUnavailable("no robot of task '" + tasks[t] + "' is left to run its " +
                                   std::to_string(d.queue[t].size()) + " samples not yet run");
    }
  }
}

}  // namespace whirl::learner
