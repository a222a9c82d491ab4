// rtaccel: the command-line tool. This file only parses and dispatches; each
// subcommand lives in commands/<name>.cpp. Every failure becomes one line on
// stderr, "rtaccel: error: <message>", and a non-zero exit: 2 when the command
// line is wrong (CLI11 errors, bad scene spec, unknown accelerator, option out
// of range), 1 when something fails while running (files, I/O, memory).
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands/commands.hpp"
#include "rtaccel/io/io_error.hpp"

namespace {

int report(const std::string& message, int code) {
  std::string line = message;
  // Keep it to one line whatever the message holds.
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  std::cerr << "rtaccel: error: " << line << std::endl;
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rtaccel::cli;
  try {
    CLI::App app{"rtaccel: build ray-tracing acceleration structures over triangle meshes and "
                 "trace rays with them",
                 "rtaccel"};
    app.require_subcommand(1);
    const std::vector<Command> commands = {add_scene_command(app), add_rays_command(app),
                                           add_trace_command(app), add_build_command(app), add_info_command(app),
                                           add_accels_command(app), add_bench_command(app),
                                           add_render_command(app)};
    // After the subcommands, so that only the root has it.
    app.set_help_all_flag("--help-all", "Print help for every subcommand and exit");
    // CLI11 reports an unknown subcommand only as "A subcommand is required".
    if (argc >= 2 && argv[1][0] != '-') {
      const std::string name = argv[1];
      std::string known;
      bool found = false;
      for (const Command& command : commands) {
        found = found || command.app->get_name() == name;
        known += (known.empty() ? "" : ", ") + command.app->get_name();
      }
      if (!found) {
        return report("unknown subcommand '" + name + "' (expected one of: " + known + ")",
                      kExitUsageError);
      }
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
      return report(e.what(), kExitUsageError);
    }

    for (const Command& command : commands) {
      if (command.app->parsed()) return command.run();
    }
    return report("no subcommand given", kExitUsageError);
  } catch (const rtaccel::io::IoError& e) {
    return report(e.what(), kExitRuntimeError);
  } catch (const std::invalid_argument& e) {
    // UsageError, rtaccel::InvalidOptions, a bad scene spec or ray kind.
    return report(e.what(), kExitUsageError);
  } catch (const std::bad_alloc&) {
    return report("out of memory", kExitRuntimeError);
  } catch (const std::exception& e) {
    return report(e.what(), kExitRuntimeError);
  } catch (...) {
    return report("unknown error", kExitRuntimeError);
  }
}
