#include "kernels_ref/census.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>

namespace matchboost {

std::vector<std::uint64_t> census_transform(std::span<const std::uint8_t> grey, int width, int height,
                                            const CensusWindow& window) {
  check_census_window(window);
  if (grey.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw std::invalid_argument("census: the image is not width x height");
  const int rx = window.width / 2, ry = window.height / 2;
  const auto at = [&](int x, int y) {
    return grey[static_cast<std::size_t>(std::clamp(y, 0, height - 1)) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(std::clamp(x, 0, width - 1))];
  };
  std::vector<std::uint64_t> out(grey.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t centre = at(x, y);
      std::uint64_t bits = 0;
      int bit = 0;
      for (int dy = -ry; dy <= ry; ++dy)
        for (int dx = -rx; dx <= rx; ++dx) {
          if (dx == 0 && dy == 0) continue;
          if (at(x + dx, y + dy) < centre) bits |= std::uint64_t{1} << bit;
          ++bit;
        }
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] = bits;
    }
  return out;
}

std::vector<std::uint8_t> census_cost_volume(std::span<const std::uint64_t> left, std::span<const std::uint64_t> right,
                                             int width, int height, int d_min, int disparities) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (left.size() != pixels || right.size() != pixels || disparities < 1)
    throw std::invalid_argument("census cost: the transforms are not width x height, or no disparities");
  std::vector<std::uint8_t> cost(pixels * static_cast<std::size_t>(disparities));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
      const std::size_t p = row + static_cast<std::size_t>(x);
      for (int k = 0; k < disparities; ++k) {
        const int xr = x - (d_min + k);
        cost[p * static_cast<std::size_t>(disparities) + static_cast<std::size_t>(k)] =
            xr < 0 || xr >= width ? kCensusOutside
                                  : static_cast<std::uint8_t>(std::popcount(left[p] ^ right[row + static_cast<std::size_t>(xr)]));
      }
    }
  return cost;
}

}  // namespace matchboost
