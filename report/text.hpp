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

/// The style sheet of the run pages (report.html of a five-bar run and of
/// a mechanism run): the contents of their <style> element.
std::string page_style();

/// A run page from its doctype to <body>: the title and page_style().
std::string page_head(const std::string& title);

/// The opening of a run page's verdict banner, <header id="verdict"
/// class="verdict V"> and its heading "V: NAME" (V in capitals); the caller
/// writes the rest and closes the header.
std::string verdict_heading(const std::string& verdict, const std::string& name);

/// The linkage animation's player in JavaScript, for a page script that has
/// defined `frames` (each frame's time first), `slider`, `button`, `label`,
/// `body` and `show(k)` (draws frame k): Play and Pause (a frame every 40
/// ms), the slider, the clock, the first frame shown and body's
/// data-animation="ready" at the end.
std::string linkage_player_script();

}  // namespace fivebar::report
