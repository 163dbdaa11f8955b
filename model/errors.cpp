#include "model/errors.hpp"

#include <sstream>

namespace fivebar {

void throw_invariant_error(const char* condition, const char* file, int line,
                           const std::string& message) {
  std::ostringstream os;
  os << "fivebar internal error: " << message << " (failed: " << condition << " at " << file
     << ":" << line << ")";
  throw InvariantError(os.str());
}

}  // namespace fivebar
