#include "host/pipeline/compute_path.hpp"

#include <stdexcept>

namespace matchboost {

const char* compute_path_name(ComputePath path) {
  switch (path) {
    case ComputePath::reference: return "reference";
    case ComputePath::cpu: return "cpu";
    case ComputePath::vulkan: return "vulkan";
  }
  return "?";
}

std::optional<ComputePath> compute_path_named(std::string_view name) {
  for (const ComputePath path : {ComputePath::reference, ComputePath::cpu, ComputePath::vulkan})
    if (name == compute_path_name(path)) return path;
  return std::nullopt;
}

PathChoice choose_compute_path(const PathRequest& request, const std::vector<vk::DeviceInfo>* devices,
                               const std::string& driver_error) {
  const bool devices_named = !request.devices.empty();
  if (request.path && *request.path != ComputePath::vulkan) {
    if (devices_named)
      throw std::invalid_argument(std::string("a Vulkan device was named, but the ") + compute_path_name(*request.path) +
                                  " path runs on the CPU");
    return {*request.path, {}, std::string(compute_path_name(*request.path)) + " path as asked"};
  }
  if (request.path || devices_named) {
    // Asked for Vulkan: each selector is resolved now, so that a missing device fails
    // before anything is read. The reason names no device: it is the same for every
    // worker of a batch, whose outputs it goes into.
    if (!devices) throw std::runtime_error("the Vulkan path was asked for, but " + driver_error);
    std::vector<std::string> selectors = devices_named ? request.devices : std::vector<std::string>{""};
    for (const std::string& selector : selectors) vk::choose_device(*devices, selector);
    return {ComputePath::vulkan, std::move(selectors), "Vulkan as asked"};
  }
  if (!devices) return {ComputePath::cpu, {}, "no Vulkan driver (" + driver_error + "); using the CPU path"};
  if (devices->empty()) return {ComputePath::cpu, {}, "no Vulkan device; using the CPU path"};
  const std::size_t first = vk::choose_device(*devices, "");  // a GPU if there is one
  if ((*devices)[first].is_gpu())
    return {ComputePath::vulkan, {std::to_string(first)}, "GPU found: Vulkan on " + (*devices)[first].name};
  return {ComputePath::cpu, {},
          "no GPU found; using the CPU path (--device lavapipe for software Vulkan: the same bits, slower)"};
}

PathChoice choose_compute_path(const PathRequest& request) {
  if (request.path && *request.path != ComputePath::vulkan) return choose_compute_path(request, nullptr);
  std::vector<vk::DeviceInfo> devices;
  try {
    devices = vk::list_devices();
  } catch (const std::exception& e) {
    return choose_compute_path(request, nullptr, e.what());
  }
  return choose_compute_path(request, &devices);
}

}  // namespace matchboost
