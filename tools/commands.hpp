#pragma once
// The subcommands of the `matchboost` executable, one file each (tools/cmd_*.cpp).

#include <span>

namespace matchboost::tools {

// Each takes the arguments after its own name and returns the process exit status.
int run_devices(std::span<char* const> args);
int run_bench(std::span<char* const> args);
int run_codebooks(std::span<char* const> args);
int run_stereo(std::span<char* const> args);
int run_flow(std::span<char* const> args);
int run_change(std::span<char* const> args);
int run_random_model(std::span<char* const> args);
int run_eval(std::span<char* const> args);
int run_train(std::span<char* const> args);
int run_pseudo_labels(std::span<char* const> args);
int run_batch(std::span<char* const> args);
int run_verify(std::span<char* const> args);

}  // namespace matchboost::tools
