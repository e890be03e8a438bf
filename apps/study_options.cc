#include "study_options.h"

#include <stdexcept>

#include "whirl/common/file_io.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;
using OJson = nlohmann::ordered_json;

constexpr const char* kStudyConfigCopy = "study-whirl.yaml";


}  // namespace

learner::WhirlConfig StudyBaseConfig(const StudyOptions& o) {
  learner::WhirlConfig base = o.config.empty() ? learner::WhirlConfig{} : learner::LoadWhirlConfigYaml(o.config);
  if (o.quick) {
    base.iterations = 2;
    base.samples = 6;
    base.elites = 3;
    base.test_samples = 3;
    base.cvae.epochs = 50;
  }
  return base;
}

std::vector<fs::path> StudyTaskFiles(const StudyOptions& o) {
  std::vector<fs::path> files;
  if (!o.task_files.empty()) {
    for (const std::string& f : o.task_files) files.emplace_back(f);
  } else if (o.tasks.empty()) {
    for (const sim::Task& t : sim::LoadTasks(o.tasks_dir)) files.push_back(t.file);
  } else {
    for (const std::string& n : o.tasks) files.push_back(fs::path(o.tasks_dir) / (n + ".yaml"));
  }
  return files;
}

std::string StudyCommandText(const StudyOptions& o) {
  return "whirl study --seeds " + std::to_string(o.seeds) + " --first-seed " + std::to_string(o.first_seed) +
         (o.quick ? " --quick" : "");
}

OJson StudyJson(const StudyOptions& o) {
  OJson j;
  j["seeds"] = o.seeds;
  j["first_seed"] = o.first_seed;
  j["config"] = o.config.empty() ? OJson(nullptr) : OJson(kStudyConfigCopy);
  j["tasks"] = OJson::array();
  for (const fs::path& f : StudyTaskFiles(o)) j["tasks"].push_back(fs::absolute(f).lexically_normal().string());
  j["methods"] = o.methods;
  j["quick"] = o.quick;
  j["session_gap"] = !o.no_session_gap;
  return j;
}

StudyOptions SaveStudy(const StudyOptions& o, bool refuse_other) {
  const fs::path out(o.out);
  const fs::path file = out / "study.json";
  const OJson j = StudyJson(o);
  const std::string config_text = o.config.empty() ? std::string() : ReadTextFile(o.config);
  if (refuse_other && fs::exists(file)) {
    const OJson old = OJson::parse(ReadTextFile(file));
    for (const auto& [key, value] : j.items()) {
      if (old.value(key, OJson()) != value) {
        throw std::invalid_argument(file.string() + ": the study there has another '" + key + "' (" +
                                    old.value(key, OJson()).dump() + ", not " + value.dump() +
                                    "): give its options again, or another --out");
      }
    }
    if (!o.config.empty() && ReadTextFile(out / kStudyConfigCopy) != config_text) {
      throw std::invalid_argument((out / kStudyConfigCopy).string() + ": the study there has another config than " +
                                  o.config);
    }
  }
  if (!o.config.empty()) WriteTextFileAtomically(out / kStudyConfigCopy, config_text);
  WriteTextFileAtomically(file, j.dump(2) + "\n");
  return LoadStudy(out);
}

StudyOptions LoadStudy(const fs::path& dir) {
  const fs::path file = dir / "study.json";
  if (!fs::exists(file)) {
    throw std::invalid_argument(file.string() + ": not there (a study's folder holds it: whirl study --slurm --out " +
                                dir.string() + " ... writes it)");
  }
  OJson j;
  try {
    j = OJson::parse(ReadTextFile(file));
  } catch (const OJson::exception& e) {
    throw std::invalid_argument(file.string() + ": not JSON: " + e.what());
  }
  StudyOptions o;
  const auto field = [&](const char* key) -> const OJson& {
    if (!j.contains(key)) throw std::invalid_argument(file.string() + ": field '" + key + "' is missing");
    return j.at(key);
  };
  try {
    o.out = dir.string();
    o.seeds = field("seeds").get<int>();
    o.first_seed = field("first_seed").get<std::uint64_t>();
    if (!field("config").is_null()) o.config = (dir / field("config").get<std::string>()).string();
    o.task_files = field("tasks").get<std::vector<std::string>>();
    o.methods = field("methods").get<std::vector<std::string>>();
    o.quick = field("quick").get<bool>();
    o.no_session_gap = !field("session_gap").get<bool>();
  } catch (const OJson::exception& e) {
    throw std::invalid_argument(file.string() + ": " + e.what());
  }
  if (o.seeds < 1) throw std::invalid_argument(file.string() + ": field 'seeds' must be >= 1");
  if (o.task_files.empty()) throw std::invalid_argument(file.string() + ": field 'tasks' is empty");
  return o;
}

}  // namespace whirl::apps
