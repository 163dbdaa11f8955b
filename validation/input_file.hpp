#pragma once
/// Reading what a user hands the program: files of bounded size that must
/// be regular files, and strings that must be UTF-8 (they reach JSON and
/// file names).

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fivebar::validation {

/// A file that cannot be read as input: what() names the path and why.
class InputFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The whole content of the regular file at path, at most max_bytes long.
/// Devices, FIFOs and directories are refused without reading (a FIFO is
/// opened non-blocking, so it cannot hang the caller); `what` names the file
/// in messages ("scenario file").
std::string read_bounded_file(const std::string& path, std::size_t max_bytes, const std::string& what);

/// The offset of the first byte that does not belong to a well-formed UTF-8
/// sequence (overlong forms, surrogates and code points above U+10FFFF are
/// ill-formed), or nothing when all of text is UTF-8.
std::optional<std::size_t> first_invalid_utf8(std::string_view text);

}  // namespace fivebar::validation
