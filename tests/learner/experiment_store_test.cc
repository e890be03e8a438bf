#include "whirl/learner/experiment_store.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "test_tmp.h"

namespace whirl::learner {
namespace {

namespace fs = std::filesystem;

SampleRecord Sample(int i) {
  SampleRecord r;
  r.iteration = i / 30;
  r.task = i % 2 ? "door_a" : "drawer_a";
  r.index = i % 30;
  r.attempt = i % 3;
  r.policy = i < 30 ? "gaussian" : "pi";
  for (int k = 0; k < twin::kPsiSize; ++k) {
    r.delta_psi[k] = std::sin(0.1 * i + k) / 3.0;  // digits that must survive the round trip
    r.psi.v[k] = 1.0 / (i + k + 1.0);
  }
  r.verdict = i % 5 == 0 ? "scene_collision" : "ok";
  r.verdict_step = i % 5 == 0 ? 17 : -1;
  r.verdict_link = i % 5 == 0 ? "link_gripper_finger_left" : "";
  r.verdict_detail = i % 5 == 0 ? "4.2 mm from the scene point \"a\"" : "";
  r.executed = i % 5 != 0;
  r.cost = r.executed ? 0.1 + i * 1e-3 : NAN;
  r.change = r.executed ? 2.0 / 3.0 : NAN;
  r.stopped = i % 7 == 0;
  r.stop_reason = r.stopped ? "pressed" : "";
  if (r.executed) r.success = i % 2 == 0;
  r.video = r.executed ? "videos/" + std::to_string(i) : "";
  return r;
}

std::string FileText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class ExperimentStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = whirl::testing::UniqueTempPath("whirl_store");
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ExperimentStoreTest, RecordsReadBackBitIdentical) {
  {
    ExperimentStore store = ExperimentStore::Create(dir_);
    for (int i = 0; i < 40; ++i) store.Append(Sample(i));
  }
  const ExperimentStore store = ExperimentStore::Resume(dir_);
  ASSERT_EQ(store.records().size(), 40u);
  EXPECT_EQ(store.torn_bytes(), 0u);
  for (int i = 0; i < 40; ++i) {
    const SampleRecord& r = store.records()[i];
    EXPECT_EQ(SampleRecordJson(r), SampleRecordJson(Sample(i))) << "record " << i;
    for (int k = 0; k < twin::kPsiSize; ++k) EXPECT_EQ(r.delta_psi[k], Sample(i).delta_psi[k]);  // bit-equal
    EXPECT_EQ(std::isnan(r.cost), i % 5 == 0);
    EXPECT_EQ(r.success.has_value(), i % 5 != 0);
  }
}

TEST_F(ExperimentStoreTest, CreateRefusesAFolderWithAnExperiment) {
  { ExperimentStore::Create(dir_).Append(Sample(0)); }
  EXPECT_THROW(ExperimentStore::Create(dir_), std::invalid_argument);
  EXPECT_THROW(ExperimentStore::Resume(dir_ / "nothing"), std::invalid_argument);
}

TEST_F(ExperimentStoreTest, ATornLastLineIsCutOffAndAppendingGoesOn) {
  { ExperimentStore store = ExperimentStore::Create(dir_);
    for (int i = 0; i < 3; ++i) store.Append(Sample(i)); }
  const std::string whole = FileText(dir_ / "record.jsonl");
  const std::string fourth = SampleRecordJson(Sample(3));
  {
    std::ofstream out(dir_ / "record.jsonl", std::ios::app | std::ios::binary);
    out << fourth.substr(0, fourth.size() / 2);  // a crash in the middle of the write
  }
  {
    ExperimentStore store = ExperimentStore::Resume(dir_);
    EXPECT_EQ(store.records().size(), 3u);
    EXPECT_EQ(store.torn_bytes(), fourth.size() / 2);
    EXPECT_EQ(FileText(dir_ / "record.jsonl"), whole);
    store.Append(Sample(3));
  }
  EXPECT_EQ(ExperimentStore::Resume(dir_).records().size(), 4u);
}

TEST_F(ExperimentStoreTest, ABadLineBeforeTheLastIsAnErrorNamingIt) {
  { ExperimentStore store = ExperimentStore::Create(dir_);
    store.Append(Sample(0)); }
  {
    std::ofstream out(dir_ / "record.jsonl", std::ios::app | std::ios::binary);
    out << "{\"iteration\": 0}\n" << SampleRecordJson(Sample(1)) << "\n";
  }
  try {
    ExperimentStore::Resume(dir_);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("record.jsonl:2"), std::string::npos) << what;
    EXPECT_NE(what.find("'task'"), std::string::npos) << what;
  }
}

TEST_F(ExperimentStoreTest, CheckpointsAppearWholeOrNotAtAll) {
  ExperimentStore store = ExperimentStore::Create(dir_);
  EXPECT_FALSE(store.HasCheckpoint(0));
  EXPECT_THROW(store.WriteCheckpoint(0, [](const fs::path& tmp) {
    std::ofstream(tmp / "pi.bin") << "half";
    throw std::runtime_error("disk full");
  }), std::runtime_error);
  EXPECT_FALSE(store.HasCheckpoint(0));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "checkpoints"), fs::directory_iterator()), 0);
  store.WriteCheckpoint(0, [](const fs::path& tmp) { std::ofstream(tmp / "pi.bin") << "weights"; });
  EXPECT_TRUE(store.HasCheckpoint(0));
  EXPECT_EQ(FileText(store.CheckpointDir(0) / "pi.bin"), "weights");
  EXPECT_THROW(store.WriteCheckpoint(0, [](const fs::path&) {}), std::invalid_argument);
  // A temporary folder a crash left behind is removed when the experiment is resumed.
  fs::create_directories(dir_ / "checkpoints" / ".tmp-iter_001");
  const ExperimentStore resumed = ExperimentStore::Resume(dir_);
  EXPECT_FALSE(fs::exists(dir_ / "checkpoints" / ".tmp-iter_001"));
  EXPECT_TRUE(resumed.HasCheckpoint(0));
}

// kill -9 at random moments while a child process appends: every record that was appended before
// the kill reads back whole and in order, and at most the one in flight is lost (cut off).
TEST_F(ExperimentStoreTest, KillNineLosesAtMostTheRecordInFlight) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 20; ++trial) {
    fs::remove_all(dir_);
    { ExperimentStore::Create(dir_); }
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ExperimentStore store = ExperimentStore::Resume(dir_);
      for (int i = 0;; ++i) store.Append(Sample(i % 1000));
    }
    // The kill lands while the child appends: after its first line is on disk (however slow
    // the machine: up to 20 s), then a random 2-60 ms more.
    for (int wait = 0; wait < 2000; ++wait) {
      std::error_code ec;
      if (fs::file_size(dir_ / "record.jsonl", ec) > 0 && !ec) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(
        std::uniform_int_distribution<int>(2000, 60000)(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const ExperimentStore store = ExperimentStore::Resume(dir_);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + std::to_string(store.records().size()) +
                 " records, " + std::to_string(store.torn_bytes()) + " bytes torn");
    EXPECT_GT(store.records().size(), 0u);
    for (std::size_t i = 0; i < store.records().size(); ++i) {
      ASSERT_EQ(SampleRecordJson(store.records()[i]), SampleRecordJson(Sample(static_cast<int>(i % 1000))));
    }
    const std::string text = FileText(dir_ / "record.jsonl");
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.back(), '\n');
  }
}

}  // namespace
}  // namespace whirl::learner
