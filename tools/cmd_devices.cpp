// `matchboost devices`: the Vulkan devices in `--device N` order, with the limits
// matchboost splits its work by.

#include "host/io/json_writer.hpp"
#include "host/vk/context.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"

#include <iostream>

namespace matchboost::tools {

namespace {

std::string device_json(std::size_t index, const vk::DeviceInfo& d) {
  return JsonObject()
      .add("device", static_cast<long long>(index))
      .add("name", d.name)
      .add("type", d.type)
      .add("description", d.describe())
      .add("max_storage_buffer_range", static_cast<long long>(d.max_storage_buffer_range))
      .add("device_local_heap", static_cast<long long>(d.device_local_heap_size))
      .add("max_memory_allocation_size", static_cast<long long>(d.max_memory_allocation_size))
      .add("subgroup_size", static_cast<long long>(d.subgroup_size))
      .add("shared_memory", static_cast<long long>(d.max_shared_memory_bytes))
      .add("workgroup_invocations", static_cast<long long>(d.max_workgroup_invocations))
      .add("timestamp_bits", static_cast<long long>(d.timestamp_valid_bits))
      .str();
}

}  // namespace

int run_devices(std::span<char* const> args) {
  cli::ArgParser parser("devices", "List the Vulkan devices (numbered as --device N takes them) and their limits.");
  parser.flag("json", "print one JSON object per device instead of the text");
  if (!parser.parse(args, std::cout)) return 0;
  const auto devices = vk::list_devices();
  if (parser.is_set("json")) {
    for (std::size_t i = 0; i < devices.size(); ++i) std::cout << device_json(i, devices[i]) << '\n';
    return 0;
  }
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const vk::DeviceInfo& d = devices[i];
    std::cout << i << ": " << d.describe() << '\n'
              << "    maxStorageBufferRange " << (d.max_storage_buffer_range >> 20) << " MiB, "
              << "device-local heap " << (d.device_local_heap_size >> 20) << " MiB, "
              << "maxMemoryAllocationSize " << (d.max_memory_allocation_size >> 20) << " MiB\n"
              << "    subgroup size " << d.subgroup_size << ", shared memory " << (d.max_shared_memory_bytes >> 10)
              << " KiB, workgroup invocations " << d.max_workgroup_invocations << ", timestamps "
              << (d.timestamp_valid_bits ? std::to_string(d.timestamp_valid_bits) + " bits" : std::string("none"))
              << '\n';
  }
  if (devices.empty()) std::cout << "no Vulkan devices\n";
  return 0;
}

}  // namespace matchboost::tools
