#include "model/parameters.hpp"

#include <cmath>
#include <string>

#include "model/errors.hpp"

namespace fivebar::model {
namespace {

void require_positive(const std::string& field, double value) {
  require_field("Parameters", std::isfinite(value) && value > 0.0, field, value, "finite and > 0");
}

}  // namespace

void Parameters::validate() const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Link& link = links[i];
    const std::string prefix = "links[" + std::to_string(i) + "].";
    require_positive(prefix + "mass", link.mass);
    require_positive(prefix + "length", link.length);
    require_positive(prefix + "inertia", link.inertia);
    require_field("Parameters", std::isfinite(link.com) && link.com >= 0.0 && link.com <= link.length,
            prefix + "com", link.com, "within [0, length] of the same link");
  }
  require_positive("base_distance", base_distance);
  require_field("Parameters", std::isfinite(gravity) && gravity >= 0.0, "gravity", gravity, "finite and >= 0");
  require_field("Parameters", std::isfinite(singularity_threshold) && singularity_threshold > 0.0 &&
              singularity_threshold < 1.0,
          "singularity_threshold", singularity_threshold, "in (0, 1)");
}

}  // namespace fivebar::model
