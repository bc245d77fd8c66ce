#include "quicksand/contact/tangential/cundall_strack.hpp"

#include <limits>

#include "quicksand/io/json_reader.hpp"

namespace qs {

CundallStrack::Settings CundallStrack::read(JsonReader& keys) {
  const auto k = keys.optional_number("stiffness", 1e-300, std::numeric_limits<double>::max());
  if (!k) keys.fail("stiffness", "is required by the cundall_strack tangential law (N/m)");
  return {*k};
}

}  // namespace qs
