#include "whirl/learner/experiment_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace whirl::learner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr const char* kRecord = "record.jsonl";

Json Number(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

double ReadNumber(const Json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(where + ": missing field '" + key + "'");
  if (it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!it->is_number()) throw std::invalid_argument(where + ": field '" + key + "' must be a number");
  return it->get<double>();
}

template <typename T>
T Read(const Json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(where + ": missing field '" + key + "'");
  try {
    return it->get<T>();
  } catch (const Json::exception&) {
    throw std::invalid_argument(where + ": field '" + key + "' has a value of the wrong type");
  }
}


void FsyncPath(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string SampleRecordJson(const SampleRecord& r) {
  Json j;
  j["iteration"] = r.iteration;
  j["task"] = r.task;
  j["index"] = r.index;
  j["attempt"] = r.attempt;
  j["policy"] = r.policy;
  j["delta_psi"] = Json::array();
  for (double x : r.delta_psi) j["delta_psi"].push_back(Number(x));
  j["psi"] = Json::array();
  for (double x : r.psi.v) j["psi"].push_back(Number(x));
  j["verdict"] = r.verdict;
  j["verdict_step"] = r.verdict_step;
  j["verdict_link"] = r.verdict_link;
  j["verdict_detail"] = r.verdict_detail;
  j["executed"] = r.executed;
  j["cost"] = Number(r.cost);
  j["change"] = Number(r.change);
  j["stopped"] = r.stopped;
  j["stop_reason"] = r.stop_reason;
  j["success"] = r.success ? Json(*r.success) : Json(nullptr);
  j["video"] = r.video;
  // Only on a sample the robot could not execute (a record without it reads as before).
  if (!r.robot_error.empty()) j["robot_error"] = r.robot_error;
  return j.dump();
}

SampleRecord ParseSampleRecord(const std::string& line, const std::string& where) {
  Json j;
  try {
    j = Json::parse(line);
  } catch (const Json::parse_error& e) {
    throw std::invalid_argument(where + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(where + ": not a JSON object");
  SampleRecord r;
  r.iteration = Read<int>(j, "iteration", where);
  r.task = Read<std::string>(j, "task", where);
  r.index = Read<int>(j, "index", where);
  r.attempt = Read<int>(j, "attempt", where);
  r.policy = Read<std::string>(j, "policy", where);
  r.delta_psi = twin::Psi::FromJson(j.contains("delta_psi") ? j["delta_psi"] : Json(),
                                     where + ": field 'delta_psi'").v;
  r.psi = twin::Psi::FromJson(j.contains("psi") ? j["psi"] : Json(), where + ": field 'psi'");
  r.verdict = Read<std::string>(j, "verdict", where);
  r.verdict_step = Read<int>(j, "verdict_step", where);
  r.verdict_link = Read<std::string>(j, "verdict_link", where);
  r.verdict_detail = Read<std::string>(j, "verdict_detail", where);
  r.executed = Read<bool>(j, "executed", where);
  r.cost = ReadNumber(j, "cost", where);
  r.change = ReadNumber(j, "change", where);
  r.stopped = Read<bool>(j, "stopped", where);
  r.stop_reason = Read<std::string>(j, "stop_reason", where);
  const auto s = j.find("success");
  if (s == j.end()) throw std::invalid_argument(where + ": missing field 'success'");
  if (!s->is_null()) {
    if (!s->is_boolean()) throw std::invalid_argument(where + ": field 'success' must be true, false or null");
    r.success = s->get<bool>();
  }
  r.video = Read<std::string>(j, "video", where);
  if (j.contains("robot_error")) r.robot_error = Read<std::string>(j, "robot_error", where);
  return r;
}

ExperimentStore::ExperimentStore(fs::path dir) : dir_(std::move(dir)) {}

ExperimentStore::ExperimentStore(ExperimentStore&& o) noexcept
    : dir_(std::move(o.dir_)), records_(std::move(o.records_)), torn_bytes_(o.torn_bytes_), fd_(o.fd_) {
  o.fd_ = -1;
}

ExperimentStore& ExperimentStore::operator=(ExperimentStore&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    dir_ = std::move(o.dir_);
    records_ = std::move(o.records_);
    torn_bytes_ = o.torn_bytes_;
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

ExperimentStore::~ExperimentStore() {
  if (fd_ >= 0) ::close(fd_);
}

namespace {
int OpenForAppend(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(path.string() + ": cannot open for appending: " + std::strerror(errno));
  }
  return fd;
}
}  // namespace

ExperimentStore ExperimentStore::Create(const fs::path& dir) {
  std::error_code ec;
  const fs::path record = dir / kRecord;
  if (fs::exists(record, ec) && fs::file_size(record, ec) > 0) {
    throw std::invalid_argument(dir.string() +
                                ": already holds an experiment (record.jsonl); resume it or "
                                "choose another folder");
  }
  fs::create_directories(dir / "checkpoints");
  ExperimentStore store(dir);
  store.fd_ = OpenForAppend(record);
  FsyncPath(dir, true);
  return store;
}

ExperimentStore ExperimentStore::Resume(const fs::path& dir) {
  const fs::path record = dir / kRecord;
  if (!fs::is_directory(dir)) throw std::invalid_argument(dir.string() + ": not a folder");
  if (!fs::exists(record)) {
    throw std::invalid_argument(record.string() + ": file not found (not an experiment folder)");
  }
  ExperimentStore store(dir);
  std::string text;
  {
    std::ifstream in(record, std::ios::binary);
    if (!in) throw std::invalid_argument(record.string() + ": cannot be read");
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  std::size_t pos = 0, good_end = 0;
  int line_number = 0;
  while (pos < text.size()) {
    ++line_number;
    const std::size_t nl = text.find('\n', pos);
    const std::string where = record.string() + ":" + std::to_string(line_number);
    if (nl == std::string::npos) break;  // no newline: the write a crash interrupted
    const std::string line = text.substr(pos, nl - pos);
    try {
      store.records_.push_back(ParseSampleRecord(line, where));
    } catch (const std::invalid_argument&) {
      // A complete but unreadable line is the torn one only when it is the last.
      if (nl + 1 < text.size()) throw;
      break;
    }
    pos = nl + 1;
    good_end = pos;
  }
  if (good_end < text.size()) {
    store.torn_bytes_ = text.size() - good_end;
    fs::resize_file(record, good_end);
    FsyncPath(record, false);
  }
  for (const auto& entry : fs::directory_iterator(dir / "checkpoints")) {
    if (entry.path().filename().string().rfind(".tmp-", 0) == 0) fs::remove_all(entry.path());
  }
  store.fd_ = OpenForAppend(record);
  return store;
}

void ExperimentStore::Append(const SampleRecord& record) {
  const std::string line = SampleRecordJson(record) + "\n";
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error((dir_ / kRecord).string() + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) {
    throw std::runtime_error((dir_ / kRecord).string() + ": fsync failed: " + std::strerror(errno));
  }
  records_.push_back(record);
}

fs::path ExperimentStore::CheckpointDir(int iteration) const {
  char name[32];
  std::snprintf(name, sizeof(name), "iter_%03d", iteration);
  return dir_ / "checkpoints" / name;
}

bool ExperimentStore::HasCheckpoint(int iteration) const {
  return fs::is_directory(CheckpointDir(iteration));
}

void ExperimentStore::WriteCheckpoint(int iteration,
                                      const std::function<void(const fs::path& tmp)>& write) {
  const fs::path final_dir = CheckpointDir(iteration);
  if (fs::exists(final_dir)) {
    throw std::invalid_argument(final_dir.string() + ": the checkpoint exists already");
  }
  const fs::path tmp = dir_ / "checkpoints" / (".tmp-" + final_dir.filename().string());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    write(tmp);
    for (const auto& entry : fs::directory_iterator(tmp)) FsyncPath(entry.path(), false);
    FsyncPath(tmp, true);
    fs::rename(tmp, final_dir);
    FsyncPath(dir_ / "checkpoints", true);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    throw;
  }
}

}  // namespace whirl::learner
