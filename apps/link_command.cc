// `whirl sim serve`: the simulated Stretch behind the link, in its own process; `whirl link
// keygen`: the CURVE keys of who may command a robot (docs/robot-link.md).

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "commands.h"
#include "whirl/link/keys.h"
#include "whirl/link/server.h"
#include "whirl/sim/served_stretch.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

std::atomic<bool> g_quit{false};
std::atomic<sim::ServedStretch*> g_robot{nullptr};

extern "C" void OnQuitSignal(int) { g_quit.store(true); }
extern "C" void OnRunstopSignal(int) {
  if (sim::ServedStretch* r = g_robot.load()) r->PressRunstop();
}

void LogLine(const std::string& line) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%H:%M:%S", std::localtime(&now));
  std::printf("[%s] %s\n", stamp, line.c_str());
  std::fflush(stdout);
}

// A person at the simulated robot, on the server's stdin: runstop, release, home, reset (the
// kitchen), demonstrate (the task, in front of the camera), quit.
void ReadConsole(sim::ServedStretch* robot) {
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line == "runstop") {
      robot->PressRunstop();
      LogLine("runstop pressed (console)");
    } else if (line == "release") {
      robot->ReleaseRunstop();
      LogLine("runstop released (console)");
    } else if (line == "home") {
      robot->Home();
      LogLine("homed (console)");
    } else if (line == "reset") {
      robot->ResetKitchen();
      LogLine("kitchen reset to the task's start (console)");
    } else if (line == "demonstrate") {
      robot->Demonstrate();
      LogLine("the simulated person demonstrates the task (console)");
    } else if (line == "quit") {
      g_quit = true;
    } else if (!line.empty()) {
      LogLine("console: unknown command '" + line + "' (runstop, release, home, reset, demonstrate, quit)");
    }
  }
}

struct ServeOptions {
  std::string task;
  std::string bind = "tcp://127.0.0.1:4710";
  int state_port = link::kDefaultStatePort;
  std::string keys;
  double time_scale = 1.0;
  bool unhomed = false;
  bool manual_resets = false;
  bool tag_card = false;
  std::string shift_camera_mm = "0,0,0";
};

void Serve(const ServeOptions& o) {
  sim::Task task = sim::LoadTaskYaml(o.task);
  // A camera nudged since the kitchen was calibrated (e.g. to test `calibrate check` and the gates).
  task.X_BC.translation() += ParseTriple(o.shift_camera_mm, "--shift-camera-mm") / 1e3;
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  sim::ServedStretchOptions so;
  so.time_scale = o.time_scale;
  so.homed = !o.unhomed;
  so.manual_resets = o.manual_resets;
  if (o.tag_card) so.robot.tag_card = sim::TagCard{};
  sim::ServedStretch backend(task, robot, so);
  link::ServerOptions lo;
  lo.bind = o.bind;
  lo.state_port = o.state_port;
  lo.keys = o.keys;
  lo.log = LogLine;
  link::RobotServer server(backend, lo);
  g_robot = &backend;
  struct sigaction quit {}, runstop {};
  quit.sa_handler = OnQuitSignal;
  runstop.sa_handler = OnRunstopSignal;
  sigaction(SIGINT, &quit, nullptr);
  sigaction(SIGTERM, &quit, nullptr);
  sigaction(SIGUSR1, &runstop, nullptr);
  std::thread(ReadConsole, &backend).detach();
  LogLine("whirl sim serve: the simulated Stretch in " + task.name + " on " + server.command_endpoint() +
          " (state on port " + std::to_string(server.state_port()) + ", time scale " + std::to_string(o.time_scale) +
          (o.unhomed ? ", not homed" : "") + (o.manual_resets ? ", manual resets" : "") +
          (o.tag_card ? ", the tag card on the gripper" : "") +
          "); stdin: runstop, release, home, reset, demonstrate, quit; SIGUSR1: runstop");
  server.Run(g_quit);
  g_robot = nullptr;
  LogLine("whirl sim serve: stopped");
}

}  // namespace

void AddSimServeCommand(CLI::App& sim, int* exit_code) {
  CLI::App* cmd = sim.add_subcommand("serve", "The simulated Stretch behind the link, until SIGINT/SIGTERM (docs/robot-link.md)");
  auto o = std::make_shared<ServeOptions>();
  cmd->add_option("--task", o->task, "Task YAML: the kitchen the simulated Stretch stands in")->required()->check(CLI::ExistingFile);
  cmd->add_option("--bind", o->bind, "Command endpoint (tcp://HOST:PORT; port 0 picks a free one)")->capture_default_str();
  cmd->add_option("--state-port", o->state_port, "State stream port (0 picks a free one)")->capture_default_str();
  cmd->add_option("--keys", o->keys, "Keys folder (`whirl link keygen`): robot.key_secret, authorized_clients/")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--time-scale", o->time_scale, "Play episodes this many times faster than real time")
      ->capture_default_str();
  cmd->add_flag("--unhomed", o->unhomed, "Start not homed (type `home` on stdin to home)");
  cmd->add_flag("--manual-resets", o->manual_resets,
                "As in a real kitchen: the robot stays where it stopped and the kitchen as it was left "
                "until `reset` on stdin (default: both back at the task's start before every episode)");
  cmd->add_flag("--tag-card", o->tag_card, "The calibration tag on a card on the gripper's camera mount");
  cmd->add_option("--shift-camera-mm", o->shift_camera_mm,
                  "Move the camera by dx,dy,dz in B (mm) from where the task puts it: a camera nudged since calibration")
      ->capture_default_str();
  cmd->callback([=] {
    if (!(o->time_scale > 0)) throw std::invalid_argument("--time-scale must be > 0");
    if (o->state_port < 0 || o->state_port > 65535) throw std::invalid_argument("--state-port must be in 0..65535");
    Serve(*o);
    *exit_code = 0;
  });
}

void AddLinkCommands(CLI::App& app, int* exit_code) {
  CLI::App* link = app.add_subcommand("link", "The Stretch link: keys of who may command a robot");
  link->require_subcommand(1);
  CLI::App* keygen = link->add_subcommand("keygen", "Make CURVE key pairs for a robot and a learner");
  auto out = std::make_shared<std::string>();
  keygen->add_option("--out", *out, "Folder for the keys (never overwritten)")->required();
  keygen->callback([=] {
    link::MakeKeysFolder(*out);
    std::printf("wrote %s/robot.key{,_secret}, learner.key{,_secret} and authorized_clients/learner.key\n"
                "on the robot:  robot.key_secret and authorized_clients/ (whirl sim serve --keys, whirl-bridge --keys)\n"
                "on the learner: learner.key_secret and robot.key (exp.yaml robot.keys)\n",
                out->c_str());
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
