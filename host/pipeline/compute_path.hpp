#pragma once
// Where a matching run's kernels execute, and the one rule that picks it when the user
// does not say: a real GPU through Vulkan if the machine has one, else the fast CPU path.
// lavapipe (or any CPU-type Vulkan device) is software Vulkan on the same cores, there
// to test the shaders, and runs several times slower than the CPU path; it runs only
// when asked for (--device lavapipe, --device N or --path vulkan). Every path computes
// the same volume bit for bit. `stereo`, `flow`, `change`, `batch` and `eval` choose
// through this rule; `verify` and `bench` compare every path they find instead.
#include "host/vk/context.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace matchboost {

// reference: the plain CPU kernels of kernels_ref/; cpu: the fast CPU path (SIMD and
// threads, bit-identical to the reference); vulkan: the compute shaders on a device.
enum class ComputePath { reference, cpu, vulkan };

const char* compute_path_name(ComputePath path);  // "reference", "cpu", "vulkan"
std::optional<ComputePath> compute_path_named(std::string_view name);

// What the user asked for: a path (none: the default rule) and Vulkan device selectors
// (as vk::ContextOptions::device takes them; naming any implies the Vulkan path).
struct PathRequest {
  std::optional<ComputePath> path;
  std::vector<std::string> devices;
};

struct PathChoice {
  ComputePath path = ComputePath::cpu;
  std::vector<std::string> devices;  // vulkan: one selector per worker; empty otherwise
  std::string reason;                // one line for the run's log and provenance
};

// The rule over a given list of devices. `devices` is null when no Vulkan driver could
// be loaded; `driver_error` then says why. Throws std::invalid_argument when the request
// contradicts itself (devices named beside the reference or CPU path), and
// std::runtime_error when a named device is not there.
PathChoice choose_compute_path(const PathRequest& request, const std::vector<vk::DeviceInfo>* devices,
                               const std::string& driver_error = "");
// The rule over this machine's devices (enumerated only when the request leaves the
// choice open or names devices).
PathChoice choose_compute_path(const PathRequest& request);

}  // namespace matchboost
