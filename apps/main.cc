// whirl: teach a Hello Robot Stretch a task from one human video, safely. One subcommand per use;
// `whirl --help` and `whirl SUBCOMMAND --help` list them.

#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "live_commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "whirl: in-the-wild human imitating robot learning (WHIRL, Bahl et al., RSS 2022) for the "
      "Hello Robot Stretch, with every sample screened in a digital twin before it moves the robot."};
  app.require_subcommand(1);
  int exit_code = 0;
  whirl::apps::AddCalibrateCommand(app, &exit_code);
  whirl::apps::AddTwinCommands(app, &exit_code);
  whirl::apps::AddSimCommands(app, &exit_code);
  whirl::apps::AddPriorCommand(app, &exit_code);
  whirl::apps::AddDemoCommand(app, &exit_code);
  whirl::apps::AddStudyCommand(app, &exit_code);
  whirl::apps::AddTrainCommand(app, &exit_code);
  whirl::apps::AddLinkCommands(app, &exit_code);
  whirl::apps::AddRecordCommand(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; every usage error exits 2, like every other bad input.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "whirl: error: %s\n", e.what());
    return 2;
  }
  return exit_code;
}
