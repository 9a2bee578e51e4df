#include "host/stumps/classifier.hpp"

#include "kernels_ref/soft_assign.hpp"

namespace matchboost {

StackConfig stack_config_for(const model::Model& model) {
  StackConfig config = stack_config_from(model.codebooks);
  config.cell = model.cell;
  config.fine = model.fine;
  return config;
}

StackConfig stack_config_to_evaluate(const model::Model& model) {
  StackConfig config = stack_config_for(model);
  config.computed_bags.fill(false);
  for (const model::Stump& s : model.stumps)
    if (s.representation != Representation::texton_mean) config.computed_bags.at(static_cast<std::size_t>(s.representation)) = true;
  return config;
}

StumpsByRepresentation stumps_for(const model::Model& model, const RepresentationStack& image) {
  StumpsByRepresentation out;
  for (const model::Stump& s : model.stumps) {
    const auto r = static_cast<std::size_t>(s.representation);
    const float unit = s.representation == Representation::texton_mean ? static_cast<float>(image.texton_scale())
                                                                        : static_cast<float>(kWeightOne);
    out[r].push_back({model.rectangles[r].at(s.rectangle), s.channel, s.theta * unit, s.a, s.b, s.absolute});
  }
  return out;
}

}  // namespace matchboost
