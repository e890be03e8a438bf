// A seeded random mutator over recorded link messages, fired at a real RobotServer on loopback
// (docs/robot-link.md, "Fuzzing"): every request must get exactly one reply within a second (no
// crash, no hang), and the process's memory must stay bounded. The corpus is one of each request
// type as the learner sends it (an execute with a 30-point trajectory, a result, ...); each
// message is mutated by flipping, inserting, deleting or repeating bytes, splicing two messages,
// replacing a JSON value by another type or an extreme number, nesting, or changing the frames.
// One in eight messages is a valid hello or heartbeat of the fuzzing session, so that mutated
// messages also reach the handlers behind the session gate.
//
//   bench/fuzz_link --seconds 600 [--seed 1] [--json OUT]      (ctest runs --seconds 20)

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "link_backend.h"
#include "whirl/link/protocol.h"

namespace {

using namespace whirl;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using Message = std::vector<std::string>;

long ResidentKb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 16, '\n');
  }
  return -1;
}

link::RobotDescription FuzzRobot() {
  link::RobotDescription d;
  d.name = "fuzz";
  for (const char* j : {"joint_lift", "joint_arm", "joint_wrist_yaw"}) d.joints.push_back({j, 0.0, 1.0, 0.5});
  d.joints.push_back({"gripper", 0.0, 1.0, 10.0});
  return d;
}

std::vector<Message> Corpus(const std::string& session) {
  json points = json::array();
  for (int i = 0; i < 30; ++i) points.push_back({{"t", 0.05 * i}, {"q", {0.0, 0.001 * i, 0.0, 0.0}}});
  const json trajectory = {{"joints", {"joint_lift", "joint_arm", "joint_wrist_yaw", "gripper"}}, {"points", points}};
  std::vector<Message> c;
  auto add = [&](link::MessageType t, json fields, Message frames = {}) {
    json h = link::MakeHeader(session, 1, t, std::move(fields));
    if (!frames.empty()) h["frames"] = frames.size();
    Message m{h.dump()};
    for (auto& f : frames) m.push_back(f);
    c.push_back(m);
  };
  add(link::MessageType::kHello, json::object());
  add(link::MessageType::kHeartbeat, {{"t", 1.0}, {"ttl_s", 0.5}});
  add(link::MessageType::kExecute, {{"trajectory", trajectory}, {"sim", {{"episode_seed", 7}}}});
  add(link::MessageType::kResult, {{"execute_seq", 3}});
  add(link::MessageType::kCapture, json::object());
  add(link::MessageType::kStop, json::object());
  add(link::MessageType::kBye, json::object());
  add(link::MessageType::kHeartbeat, json::object(), {std::string("\x89PNG\r\n\x1a\n", 8), std::string(64, 'x')});
  return c;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  Message Mutate(const std::vector<Message>& corpus) {
    Message m = corpus[Pick(corpus.size())];
    const int rounds = 1 + static_cast<int>(Pick(4));
    for (int r = 0; r < rounds; ++r) Once(m, corpus);
    return m;
  }

 private:
  std::size_t Pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

  void Bytes(std::string& s) {
    switch (Pick(5)) {
      case 0:  // flip a bit
        if (!s.empty()) s[Pick(s.size())] ^= static_cast<char>(1 << Pick(8));
        break;
      case 1:  // insert random bytes
        s.insert(s.empty() ? 0 : Pick(s.size()), std::string(1 + Pick(16), static_cast<char>(Pick(256))));
        break;
      case 2:  // delete a run
        if (!s.empty()) {
          const std::size_t at = Pick(s.size());
          s.erase(at, 1 + Pick(std::min<std::size_t>(64, s.size() - at)));
        }
        break;
      case 3:  // truncate
        s.resize(s.empty() ? 0 : Pick(s.size()));
        break;
      default:  // repeat a run (long strings, deep brackets)
        if (!s.empty()) {
          const std::size_t at = Pick(s.size());
          const std::string run = s.substr(at, 1 + Pick(8));
          std::string more;
          for (std::size_t i = 0, n = 1 + Pick(2000); i < n; ++i) more += run;
          s.insert(at, more);
        }
    }
  }

  json Extreme() {
    switch (Pick(10)) {
      case 0: return nullptr;
      case 1: return "";
      case 2: return json::array();
      case 3: return json::object();
      case 4: return -1;
      case 5: return 1e308;
      case 6: return std::numeric_limits<std::int64_t>::max();
      case 7: return std::numeric_limits<std::uint64_t>::max();
      case 8: return -0.0;
      default: return std::string(Pick(5000), 'a');
    }
  }

  // Replaces one value somewhere in the JSON tree (or nests it deeper).
  void Value(json& j, int depth = 0) {
    if ((!j.is_object() && !j.is_array()) || j.empty() || depth > 6 || Pick(3) == 0) {
      j = Pick(4) == 0 ? json::array({j}) : Extreme();
      return;
    }
    if (j.is_object()) {
      auto it = j.begin();
      std::advance(it, Pick(j.size()));
      if (Pick(8) == 0) {
        j.erase(it);
      } else {
        Value(*it, depth + 1);
      }
    } else {
      Value(j[Pick(j.size())], depth + 1);
    }
  }

  void Once(Message& m, const std::vector<Message>& corpus) {
    switch (Pick(6)) {
      case 0:
      case 1: {  // a JSON-aware change of the header
        json j = json::parse(m[0], nullptr, false);
        if (j.is_discarded()) {
          Bytes(m[0]);
        } else {
          Value(j);
          m[0] = j.dump();
        }
        break;
      }
      case 2:  // bytes of the header
        Bytes(m[0]);
        break;
      case 3: {  // splice another message's header in
        const Message& o = corpus[Pick(corpus.size())];
        const std::size_t a = Pick(m[0].size() + 1), b = Pick(o[0].size() + 1);
        m[0] = m[0].substr(0, a) + o[0].substr(b);
        break;
      }
      case 4:  // frames added or removed
        if (m.size() > 1 && Pick(2) == 0) {
          m.pop_back();
        } else {
          m.push_back(std::string(Pick(1 << 16), static_cast<char>(Pick(256))));
        }
        break;
      default:  // bytes of a frame
        if (m.size() > 1) Bytes(m[1 + Pick(m.size() - 1)]);
        else Bytes(m[0]);
    }
  }

  std::mt19937_64 rng_;
};

struct Tally {
  long sent = 0, replies = 0, refused = 0, hangs = 0;
  long rss_start_kb = 0, rss_max_kb = 0;
  double seconds = 0;
};

// Mutated messages (and one in eight of the session's own) at the robot side for `seconds`,
// each reply awaited; stops at the first hang.
Tally Fuzz(const std::string& endpoint, double seconds, std::uint64_t seed) {
  zmq::context_t context(1);
  zmq::socket_t dealer(context, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.connect(endpoint);
  const std::string session = "fuzz";
  const std::vector<Message> corpus = Corpus(session);
  Mutator mutator(seed);
  std::int64_t seq = 1000;
  Tally t;
  t.rss_start_kb = ResidentKb();
  t.rss_max_kb = t.rss_start_kb;
  const auto start = Clock::now();
  const auto until = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto next_report = start + std::chrono::seconds(60);
  while (Clock::now() < until) {
    Message m;
    if (t.sent % 8 == 0) {  // the session's own valid traffic
      m = {link::MakeHeader(session, ++seq, t.sent % 64 == 0 ? link::MessageType::kHello : link::MessageType::kHeartbeat).dump()};
    } else {
      m = mutator.Mutate(corpus);
    }
    std::vector<zmq::const_buffer> parts;
    for (const std::string& p : m) parts.emplace_back(zmq::buffer(p));
    zmq::send_multipart(dealer, parts);
    ++t.sent;
    zmq::pollitem_t item{dealer.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(1000));
    if (!(item.revents & ZMQ_POLLIN)) {
      ++t.hangs;
      std::fprintf(stderr, "fuzz_link: no reply in 1 s to message %ld: %.200s\n", t.sent, m[0].c_str());
      break;
    }
    std::vector<zmq::message_t> reply;
    (void)zmq::recv_multipart(dealer, std::back_inserter(reply));
    ++t.replies;
    const json r = json::parse(reply[0].to_string_view(), nullptr, false);
    if (r.is_discarded() || !r.contains("ok")) {
      std::fprintf(stderr, "fuzz_link: a malformed reply to message %ld\n", t.sent);
      ++t.hangs;
      break;
    }
    t.refused += !r["ok"].get<bool>();
    if (t.sent % 1000 == 0) t.rss_max_kb = std::max(t.rss_max_kb, ResidentKb());
    if (Clock::now() > next_report) {
      std::printf("fuzz_link: %ld messages, %ld refused, RSS %ld MB\n", t.sent, t.refused, ResidentKb() / 1024);
      std::fflush(stdout);
      next_report += std::chrono::seconds(60);
    }
  }
  t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fuzz the Stretch link's robot side with mutated messages"};
  double seconds = 20;
  std::uint64_t seed = 1;
  std::string json_out;
  app.add_option("--seconds", seconds)->capture_default_str();
  app.add_option("--seed", seed)->capture_default_str();
  app.add_option("--json", json_out);
  CLI11_PARSE(app, argc, argv);

  bench::TimedBackend backend(FuzzRobot(), {0.0, 0.0, 0.0, 0.0}, std::string("\x89PNG", 4), "", 3, 0.02);
  const Tally t = [&] {
    const bench::ServerThread server(backend);
    return Fuzz(server.endpoint(), seconds, seed);
  }();
  const long growth_kb = t.rss_max_kb - t.rss_start_kb;
  std::printf("fuzz_link: %.0f s, %ld messages (%.0f/s), %ld replies, %ld refused, %ld hangs; RSS %ld MB at the start, "
              "at most %ld MB (+%ld MB)\n",
              t.seconds, t.sent, t.sent / t.seconds, t.replies, t.refused, t.hangs, t.rss_start_kb / 1024,
              t.rss_max_kb / 1024, growth_kb / 1024);
  if (!json_out.empty()) {
    std::ofstream(json_out) << json{{"command", "bench/fuzz_link --seconds " + std::to_string(seconds)},
                                    {"seconds", t.seconds}, {"messages", t.sent}, {"replies", t.replies},
                                    {"refused", t.refused}, {"hangs", t.hangs}, {"rss_start_kb", t.rss_start_kb},
                                    {"rss_max_kb", t.rss_max_kb}}
                                   .dump(2)
                            << "\n";
  }
  // Bounded memory: the corpus' largest mutations are a few MB; growth beyond 256 MB is a leak.
  return t.hangs == 0 && t.replies == t.sent && growth_kb < 256 * 1024 ? 0 : 1;
}
