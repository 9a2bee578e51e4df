// One stump as the stump kernels read it (std430: nine 4-byte members); mirrors
// GpuStump in host/stump_groups.hpp.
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
};
