#pragma once
/// Text helpers shared by the pages fivebar writes (report.html, the paper
/// reproduction, the benchmark diagrams).

#include <string>

namespace fivebar::report {

/// s with &, <, > and " replaced by their entities: safe in XML/HTML text
/// and in double-quoted attribute values.
std::string escape_xml(const std::string& s);

/// v printed with a printf format for one double ("%.3g" by default).
std::string format_number(double v, const char* format = "%.3g");

}  // namespace fivebar::report
