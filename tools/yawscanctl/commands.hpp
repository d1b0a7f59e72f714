// yawscanctl's subcommands, one registration function per group. Exit codes (docs/cli.md):
// 0 success, 1 runtime failure (daemon unreachable, I/O), 2 usage error, 3 invalid config.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace yawscan::tools {

enum ExitCode { kOk = 0, kFailure = 1, kUsage = 2, kInvalidConfig = 3 };

// A subcommand stores its action here; main() runs the one that was parsed.
using Action = std::function<int()>;

void add_config_commands(CLI::App& app, Action& action);
void add_status_command(CLI::App& app, Action& action);
void add_lms_commands(CLI::App& app, Action& action);
void add_drive_commands(CLI::App& app, Action& action);
void add_base_commands(CLI::App& app, Action& action);
void add_demo_command(CLI::App& app, Action& action);
void add_replay_command(CLI::App& app, Action& action);
void add_eval_commands(CLI::App& app, Action& action);
void add_eval_reconstruct_command(CLI::App& eval, Action& action);  // under `eval`
void add_map2d_command(CLI::App& app, Action& action);
void add_record_command(CLI::App& app, Action& action);
void add_stream_commands(CLI::App& app, Action& action);
void add_scan_commands(CLI::App& app, Action& action);
void add_counters_command(CLI::App& app, Action& action);
void add_register_command(CLI::App& app, Action& action);

}  // namespace yawscan::tools
