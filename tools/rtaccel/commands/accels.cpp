// rtaccel accels: the registered acceleration structure names, one per line.
#include <iostream>
#include <string>

#include "commands.hpp"

namespace rtaccel::cli {

Command add_accels_command(CLI::App& root) {
  CLI::App* app = root.add_subcommand(
      "accels", "List the acceleration structures that --accel accepts, one per line");
  return {app, [] {
            for (const std::string& name : accelerator_names()) std::cout << name << '\n';
            return kExitOk;
          }};
}

}  // namespace rtaccel::cli
