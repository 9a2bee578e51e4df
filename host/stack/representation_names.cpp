// representation_name on its own: the model file's reader needs it without the rest of
// the stack (the fuzz targets, fuzz/, link the readers alone).
#include "host/stack/representation_stack.hpp"

namespace matchboost {

const char* representation_name(Representation r) {
  switch (r) {
    case Representation::texton_words: return "texton_words";
    case Representation::sift_words: return "sift_words";
    case Representation::ltp_words: return "ltp_words";
    case Representation::selfsim_words: return "selfsim_words";
    case Representation::texton_mean: return "texton_mean";
  }
  return "unknown";
}

}  // namespace matchboost
