#pragma once
// `filmcomp farm`: a shot's frames rendered on a Slurm cluster as one array job, each task
// running `filmcomp render` on its chunk of frames.

namespace filmcomp {

// The farm part of `filmcomp --help`.
extern const char* const kFarmUsage;

// `filmcomp farm ...` with the arguments after "farm" (argv[0] is "submit" or "status").
// Returns the exit status: 0 success, 1 bad input, a Slurm or render failure, 2 misuse.
int farmCommand(int argc, char** argv);

}  // namespace filmcomp
