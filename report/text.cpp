#include "report/text.hpp"

#include <algorithm>
#include <cctype>

#include <cstdio>

namespace fivebar::report {

std::string escape_xml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string format_number(double v, const char* format) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string page_style() {
  return "body{font-family:'Liberation Sans',Arial,sans-serif;max-width:1040px;margin:1.5em auto;padding:0 1em;color:#222}\n"
         "h1{margin:0 0 .3em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\n"
         ".verdict{padding:1em 1.2em;border-radius:6px;border:2px solid}\n"
         ".verdict.pass{background:#e8f5e9;border-color:#2e7d32}.verdict.fail{background:#ffebee;border-color:#c62828}\n"
         ".verdict.aborted{background:#fff3e0;border-color:#ef6c00}\n"
         "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\n"
         "th{background:#f4f4f4}td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
         "td.pass{color:#2e7d32;font-weight:bold}td.fail{color:#c62828;font-weight:bold}.muted{color:#777}\n"
         "figure{margin:1.2em 0}figure svg{width:100%;height:auto}figcaption{color:#444;font-size:.92em}\n"
         ".notice{background:#fff8e1;border:1px solid #f9a825;padding:.6em .8em}\n"
         "#linkage-svg{width:100%;max-width:640px;height:auto;border:1px solid #ddd;background:#fff}\n"
         ".controls{display:flex;gap:1em;align-items:center;margin:.4em 0}.controls input{flex:1;max-width:480px}\n";
}

std::string page_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n<title>" +
         escape_xml(title) + "</title>\n<style>\n" + page_style() + "</style>\n</head>\n<body>\n";
}

std::string verdict_heading(const std::string& verdict, const std::string& name) {
  std::string upper = verdict;
  std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return "<header id=\"verdict\" class=\"verdict " + escape_xml(verdict) + "\">\n<h1>" + escape_xml(upper) + ": " + escape_xml(name) +
         "</h1>\n";
}

std::string linkage_player_script() {
  return R"JS(  // frame k drawn, its time on the clock, the slider at it
  function display(k) {
    show(k);
    label.textContent = 't = ' + frames[k][0].toFixed(3) + ' s';
    slider.value = String(k);
  }
  var timer = null, current = 0;
  function stop() {
    if (timer !== null) window.clearInterval(timer);
    timer = null;
    button.textContent = 'Play';
  }
  function tick() {
    current = Math.min(frames.length - 1, current + 1);
    display(current);
    if (current + 1 >= frames.length) stop();
  }
  button.addEventListener('click', function () {
    if (timer !== null) { stop(); return; }
    current = Number(slider.value);
    if (current + 1 >= frames.length) current = 0;
    button.textContent = 'Pause';
    timer = window.setInterval(tick, 40);
  });
  slider.addEventListener('input', function () { stop(); display(Number(slider.value)); });
  display(0);
  body.setAttribute('data-animation', 'ready');
)JS";
}

}  // namespace fivebar::report
