// The default-path rule (host/pipeline/compute_path.hpp) over made-up device lists, and on this
// machine's own devices.

#include "host/pipeline/compute_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

namespace matchboost {
namespace {

vk::DeviceInfo device(const std::string& name, const std::string& type, VkDriverId driver = {}) {
  vk::DeviceInfo info;
  info.name = name;
  info.type = type;
  info.driver_id = driver;
  return info;
}

const vk::DeviceInfo kLavapipe = device("llvmpipe (LLVM 15.0.6, 256 bits)", "cpu", VK_DRIVER_ID_MESA_LLVMPIPE);
const vk::DeviceInfo kIntegrated = device("Intel(R) UHD Graphics 770", "integrated");
const vk::DeviceInfo kDiscrete = device("NVIDIA H100 80GB HBM3", "discrete");

PathRequest asking_for(std::optional<ComputePath> path, std::vector<std::string> devices = {}) {
  return {path, std::move(devices)};
}

TEST(ComputePath, NamesRoundTrip) {
  for (const ComputePath path : {ComputePath::reference, ComputePath::cpu, ComputePath::vulkan})
    EXPECT_EQ(compute_path_named(compute_path_name(path)), path);
  EXPECT_FALSE(compute_path_named("fast-cpu").has_value());
  EXPECT_FALSE(compute_path_named("auto").has_value());
}

TEST(ComputePath, WithoutAGpuTheDefaultIsTheCpuPathNotLavapipe) {
  const std::vector<vk::DeviceInfo> devices = {kLavapipe};
  const PathChoice choice = choose_compute_path({}, &devices);
  EXPECT_EQ(choice.path, ComputePath::cpu);
  EXPECT_TRUE(choice.devices.empty());
  EXPECT_NE(choice.reason.find("no GPU found"), std::string::npos) << choice.reason;
  EXPECT_NE(choice.reason.find("--device lavapipe"), std::string::npos) << choice.reason;
}

TEST(ComputePath, AGpuIsTheDefaultTheDiscreteOneFirst) {
  const std::vector<vk::DeviceInfo> lavapipe_then_gpu = {kLavapipe, kIntegrated};
  PathChoice choice = choose_compute_path({}, &lavapipe_then_gpu);
  EXPECT_EQ(choice.path, ComputePath::vulkan);
  EXPECT_EQ(choice.devices, std::vector<std::string>{"1"});
  EXPECT_NE(choice.reason.find(kIntegrated.name), std::string::npos) << choice.reason;

  const std::vector<vk::DeviceInfo> both = {kIntegrated, kLavapipe, kDiscrete};
  choice = choose_compute_path({}, &both);
  EXPECT_EQ(choice.path, ComputePath::vulkan);
  EXPECT_EQ(choice.devices, std::vector<std::string>{"2"});
}

TEST(ComputePath, LavapipeRunsWhenNamedOrWhenVulkanIsAskedFor) {
  const std::vector<vk::DeviceInfo> devices = {kLavapipe};
  for (const PathRequest& request : {asking_for(std::nullopt, {"lavapipe"}), asking_for(std::nullopt, {"0"}),
                                     asking_for(std::nullopt, {"LLVMpipe"}), asking_for(ComputePath::vulkan)}) {
    const PathChoice choice = choose_compute_path(request, &devices);
    EXPECT_EQ(choice.path, ComputePath::vulkan);
    EXPECT_EQ(choice.devices.size(), 1u);
    EXPECT_EQ(choice.reason, "Vulkan as asked");
  }
  // One worker per named device, in order (batch --devices).
  EXPECT_EQ(choose_compute_path(asking_for(std::nullopt, {"lavapipe", "0"}), &devices).devices,
            (std::vector<std::string>{"lavapipe", "0"}));
}

TEST(ComputePath, TheCpuPathsRunAsAskedEvenBesideAGpu) {
  const std::vector<vk::DeviceInfo> devices = {kDiscrete};
  for (const ComputePath path : {ComputePath::reference, ComputePath::cpu}) {
    const PathChoice choice = choose_compute_path(asking_for(path), &devices);
    EXPECT_EQ(choice.path, path);
    EXPECT_TRUE(choice.devices.empty());
  }
}

TEST(ComputePath, ContradictionsAndMissingDevicesAreErrors) {
  const std::vector<vk::DeviceInfo> devices = {kLavapipe};
  EXPECT_THROW(choose_compute_path(asking_for(ComputePath::cpu, {"0"}), &devices), std::invalid_argument);
  EXPECT_THROW(choose_compute_path(asking_for(ComputePath::reference, {"lavapipe"}), &devices), std::invalid_argument);
  EXPECT_THROW(choose_compute_path(asking_for(std::nullopt, {"no-such-gpu"}), &devices), std::runtime_error);
  EXPECT_THROW(choose_compute_path(asking_for(std::nullopt, {"3"}), &devices), std::runtime_error);
  const std::vector<vk::DeviceInfo> none;
  EXPECT_THROW(choose_compute_path(asking_for(ComputePath::vulkan), &none), std::runtime_error);
}

TEST(ComputePath, WithoutAVulkanDriverTheDefaultSaysSoAndVulkanFails) {
  const PathChoice choice = choose_compute_path({}, nullptr, "vkCreateInstance: no Vulkan 1.1 driver found");
  EXPECT_EQ(choice.path, ComputePath::cpu);
  EXPECT_NE(choice.reason.find("no Vulkan driver (vkCreateInstance"), std::string::npos) << choice.reason;
  const std::vector<vk::DeviceInfo> none;
  EXPECT_EQ(choose_compute_path({}, &none).path, ComputePath::cpu);
  try {
    choose_compute_path(asking_for(ComputePath::vulkan), nullptr, "no driver here");
    FAIL() << "the Vulkan path without a driver did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no driver here"), std::string::npos) << e.what();
  }
}

// On this machine: a GPU among its devices means Vulkan by default, else the CPU path
// (on the development and CI machines, lavapipe alone: the CPU path).
TEST(ComputePath, ThisMachinesDefault) {
  const std::vector<vk::DeviceInfo> devices = vk::list_devices();
  const bool has_gpu = std::any_of(devices.begin(), devices.end(), [](const vk::DeviceInfo& d) { return d.is_gpu(); });
  const PathChoice choice = choose_compute_path({});
  EXPECT_EQ(choice.path, has_gpu ? ComputePath::vulkan : ComputePath::cpu) << choice.reason;
  const bool has_lavapipe =
      std::any_of(devices.begin(), devices.end(), [](const vk::DeviceInfo& d) { return d.is_lavapipe(); });
  if (!has_lavapipe) GTEST_SKIP() << "no lavapipe here (mesa-vulkan-drivers)";
  EXPECT_EQ(choose_compute_path(asking_for(std::nullopt, {"lavapipe"})).path, ComputePath::vulkan);
}

}  // namespace
}  // namespace matchboost
