#pragma once
// Which pairs of a manifest one process takes: shard K of N takes every N-th pair
// starting at K (pairs counted from 0 in manifest order, comments and blank lines not
// counted), so N processes with K = 0 .. N-1 cover the manifest exactly once and never
// write the same output folder.
//
// Without --shard, the shard comes from the job engine running the process:
//  * Slurm job arrays (sbatch --array): SLURM_ARRAY_TASK_ID is the task's array index,
//    SLURM_ARRAY_TASK_COUNT the number of tasks, SLURM_ARRAY_TASK_MIN the lowest index
//    and SLURM_ARRAY_TASK_STEP the step (--array=1-7:2 gives 1, 3, 5, 7), so
//    K = (ID - MIN) / STEP and N = COUNT. An index list that is not one evenly spaced
//    range (--array=1,2,9) has no such K and is refused: use --shard there.
//  * Kubernetes Indexed Jobs (completionMode: Indexed): JOB_COMPLETION_INDEX is the pod's
//    index, 0 .. spec.completions - 1. Kubernetes does not export the number of
//    completions, so it is given as --shard-count N.
// Otherwise there is one shard, 0/1.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace matchboost::batch {

struct Shard {
  int index = 0;  // K
  int count = 1;  // N
  std::string source = "default";  // "--shard", "slurm", "kubernetes" or "default"

  bool takes(std::size_t position) const {
    return position % static_cast<std::size_t>(count) == static_cast<std::size_t>(index);
  }
  std::string label() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "K/N" with 0 <= K < N; std::invalid_argument naming the text otherwise.
Shard parse_shard(const std::string& text);

// Looks up an environment variable; nullptr when unset (std::getenv by default).
using Environment = std::function<const char*(const char*)>;

// The shard from --shard (`option`, "" when absent), else the environment as above.
// `shard_count` is --shard-count (nullopt when absent). Throws std::invalid_argument
// naming the variable or option and what is wrong: a non-integer, an index outside the
// count, a Slurm index off its range's step, JOB_COMPLETION_INDEX without --shard-count,
// or --shard-count without JOB_COMPLETION_INDEX.
Shard resolve_shard(const std::string& option, std::optional<int> shard_count, const Environment& environment);

}  // namespace matchboost::batch
