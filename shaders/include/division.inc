// n / d for n < 2^31 from host/vk/shader_division.hpp's (d, magic, shift): a multiply-high
// and a shift instead of an integer division, which lavapipe runs lane by lane.
uint divide(uint n, uint d, uint magic, uint shift) {
  uint high, low;
  umulExtended(n, magic, high, low);
  return d == 1u ? n : high >> shift;
}
