// The rtaccel subcommands. Each lives in its own file, registers its options
// on the root CLI11 app and returns the function that runs it once parsing
// succeeded. main.cpp only parses, dispatches and turns exceptions into
// one-line errors and exit codes (see docs/cli.md).
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/io/scene_file.hpp"

namespace rtaccel::cli {

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;  // files, I/O, anything found while running
inline constexpr int kExitUsageError = 2;    // the command line itself is wrong

// A command-line mistake found after CLI11's parse (e.g. two options that do
// not fit together). main.cpp reports it like a CLI11 error, with exit code 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_scene_command(CLI::App& root);
Command add_rays_command(CLI::App& root);
Command add_trace_command(CLI::App& root);
Command add_build_command(CLI::App& root);
Command add_info_command(CLI::App& root);
Command add_accels_command(CLI::App& root);
Command add_bench_command(CLI::App& root);
Command add_render_command(CLI::App& root);

// ---- shared by the subcommands (common.cpp) ----------------------------------

// Validators applied to the option's text before CLI11 converts it.
// Decimal: digits only (CLI11 alone would read "010" as octal, "0x10" as hex
// and "-1" as 2^64-1 for a 64-bit unsigned option); strips leading zeros.
const CLI::Validator& decimal_validator();
// Finite: a finite floating-point number (rejects nan and inf).
const CLI::Validator& finite_validator();

// --accel (when with_accel), --threads, --leaf-size, --sah-leaf-size, --max-depth, --sah-bins,
// --sah-traversal-cost, --sah-triangle-cost, bound to `options` (whose
// current values are shown as defaults). Value ranges of the builder options
// are the library's to check (make_accelerator throws InvalidOptions).
void add_build_options(CLI::App& app, BuildOptions& options, bool with_accel = true);

// make_accelerator, with an InvalidOptions message that names a builder
// option by its field (e.g. "max_leaf_size must be ...") prefixed with the
// command-line flag that sets it ("--leaf-size: max_leaf_size must be ...").
std::unique_ptr<Accelerator> build_accelerator(const TriangleMesh& mesh, const BuildOptions& options);

// io::build_scene with `options` for every structure, its InvalidOptions
// named by flag as build_accelerator does.
io::BuiltScene build_scene(io::SceneDescription description, const BuildOptions& options);

// --scene FILE, which excludes `mesh` (--mesh, or info's positional M).
CLI::Option* add_scene_option(CLI::App& app, std::string& scene, CLI::Option* mesh);
// A UsageError "<mesh_name> or --scene is required" when both are empty.
void require_mesh_or_scene(const std::string& mesh, const std::string& scene, const std::string& mesh_name);

// The number of threads `--threads 0` stands for.
unsigned resolved_threads(unsigned requested);

// Milliseconds since `start`, on the steady clock.
double elapsed_ms(std::chrono::steady_clock::time_point start);

// The process's resident memory and its peak (Linux: VmRSS and VmHWM of
// /proc/self/status), in bytes; nullopt where the system does not say.
struct ResidentMemory {
  std::size_t current = 0, peak = 0;
};
std::optional<ResidentMemory> resident_memory();
// Starts the peak over from the current resident memory (Linux: "5" to
// /proc/self/clear_refs); false where that cannot be done.
bool reset_peak_resident_memory();

}  // namespace rtaccel::cli
