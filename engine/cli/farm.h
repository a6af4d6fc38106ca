#pragma once
// `filmcomp farm`: a shot's frames rendered on a Slurm cluster as one array job, each task
// running `filmcomp render` on its chunk of frames.
#include "engine/cli/usage.h"

#include <string>
#include <vector>

namespace filmcomp {

// `filmcomp farm submit ARGS...` and `filmcomp farm status ARGS...`, with the arguments after the
// command's name. Misuse throws UsageError, bad input or a Slurm failure Error; returns the exit
// status (0, or 1 when `submit --wait` saw a task fail).
int farmSubmit(const cli::Command& command, const std::vector<std::string>& args);
int farmStatus(const std::vector<std::string>& args);

}  // namespace filmcomp
