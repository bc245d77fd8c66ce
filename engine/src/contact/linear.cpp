#include "quicksand/contact/normal/linear.hpp"

#include <limits>

#include "quicksand/io/json_reader.hpp"

namespace qs {

LinearNormal::Settings LinearNormal::read(JsonReader& keys) {
  const auto k = keys.optional_number("stiffness", 1e-300, std::numeric_limits<double>::max());
  if (!k) keys.fail("stiffness", "is required by the linear normal law (N/m)");
  return {*k};
}

}  // namespace qs
