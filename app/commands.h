#pragma once
// One registration function per subcommand (CLI11's subcommand-in-files pattern): each binds
// its flags to the library's parameter structs and installs a callback that runs it.
#include <CLI/CLI.hpp>

namespace fl::app {

// Exit codes shared by every subcommand (documented in the README).
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;   // unreadable / malformed input, I/O failure
inline constexpr int kExitUsage = 2;      // bad command line
inline constexpr int kExitInternal = 3;   // a bug: please report
inline constexpr int kExitInterrupted = 130;

// Thrown by a subcommand that ends with its own exit code after reporting on its own (batch: 1
// when an input failed, 130 when interrupted with a valid report).
struct CommandExit {
  int code;
};

void add_extract_command(CLI::App& app);
void add_batch_command(CLI::App& app);
#ifdef FL_HAVE_GENERATE
void add_generate_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
#endif
void add_bench_command(CLI::App& app);
#ifdef FL_HAVE_ABC
void add_abc_truth_command(CLI::App& app);
void add_bench_abc_command(CLI::App& bench);  // `bench abc`, registered by add_bench_command
#endif
#ifdef FL_HAVE_RENDER
void add_render_command(CLI::App& app);
#endif
#ifdef FL_HAVE_VIEWER
void add_view_command(CLI::App& app);
#endif

}  // namespace fl::app
