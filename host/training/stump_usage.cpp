#include "host/training/stump_usage.hpp"

#include "host/features/texton.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>

namespace matchboost::training {
namespace {

const char* size_octave(const box::BoxRect& r) {
  const int side = std::max(r.x1 - r.x0, r.y1 - r.y0);
  if (side <= 1) return "1";
  if (side <= 3) return "2-3";
  if (side <= 7) return "4-7";
  if (side <= 15) return "8-15";
  return "16+";
}

}  // namespace

std::string channel_family(const model::Model& model, const model::Stump& stump) {
  if (stump.representation != Representation::texton_mean) return "words";
  if (stump.channel < features::kTextonDims) return "texton";
  const std::uint32_t fine = stump.channel - features::kTextonDims;
  return model.fine.lab && fine < 3 ? "lab" : "census";
}

std::string stump_usage_csv(const model::Model& model, int block) {
  if (block < 1) throw std::invalid_argument("stump usage: the block of rounds must be at least 1");
  std::string csv = "first_round,last_round,representation,family,size,stumps\n";
  const std::size_t n = model.stumps.size(), step = static_cast<std::size_t>(block);
  for (std::size_t first = 0; first < n; first += step) {
    const std::size_t last = std::min(n, first + step);
    std::map<std::tuple<int, std::string, std::string>, int> counts;
    for (std::size_t m = first; m < last; ++m) {
      const model::Stump& s = model.stumps[m];
      const auto r = static_cast<std::size_t>(s.representation);
      ++counts[{static_cast<int>(r), channel_family(model, s), size_octave(model.rectangles[r].at(s.rectangle))}];
    }
    for (const auto& [key, count] : counts)
      csv += std::to_string(first + 1) + ',' + std::to_string(last) + ',' +
             representation_name(static_cast<Representation>(std::get<0>(key))) + ',' + std::get<1>(key) + ',' +
             std::get<2>(key) + ',' + std::to_string(count) + '\n';
  }
  return csv;
}

}  // namespace matchboost::training
