// One stump as the stump kernels read it; mirrors GpuStump in host/stumps/stump_groups.hpp.
// Twelve 4-byte members: an array of them has a 48-byte stride in std430 and std140
// alike, so storage and uniform buffers hold the same bytes.
struct Stump {
  int x0;
  int y0;
  int x1;
  int y1;
  uint channel;  // relative to the first plane of the bound integral ranges
  float threshold;
  int a;
  int b;
  uint absolute;  // 1: the test is on |S1 - S2| (stump.inc)
  uint slot;  // the stereo border pass's sorted copies: the stump's place in its group
  uint padding1;
  uint padding2;
};
