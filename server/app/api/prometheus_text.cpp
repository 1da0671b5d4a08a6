#include "api/prometheus_text.hpp"

#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <utility>

namespace hitch::app {

namespace {
bool is_alpha_or_underscore(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

void append_uint(std::string& out, std::uint64_t value) {
  std::array<char, 24> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  out.append(buf.data(), r.ptr);
}

void append_escaped_label_value(std::string& out, std::string_view value) {
  for (const char c : value) {
    switch (c) {
      case '\\': out += "\\\\"; break;
      case '"': out += "\\\""; break;
      case '\n': out += "\\n"; break;
      default: out += c; break;
    }
  }
}
}  // namespace

std::string_view to_string(MetricType type) noexcept {
  switch (type) {
    case MetricType::kCounter: return "counter";
    case MetricType::kGauge: return "gauge";
    case MetricType::kHistogram: return "histogram";
  }
  return "untyped";
}

void append_number(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "NaN";
    return;
  }
  if (std::isinf(value)) {
    out += value > 0.0 ? "+Inf" : "-Inf";
    return;
  }
  const double magnitude = std::fabs(value);
  const std::chars_format format = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude < 1e15)
                                       ? std::chars_format::fixed
                                       : std::chars_format::scientific;
  // Shortest round-trip: at most 17 significant digits, "-0.000" and an exponent around them.
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value, format);
  assert(r.ec == std::errc{});
  out.append(buf.data(), r.ptr);
}

std::string format_number(double value) {
  std::string out;
  append_number(out, value);
  return out;
}

std::string escape_label_value(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  append_escaped_label_value(out, value);
  return out;
}

std::string escape_help(std::string_view help) {
  std::string out;
  out.reserve(help.size());
  for (const char c : help) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

bool is_valid_metric_name(std::string_view name) noexcept {
  if (name.empty() || !(is_alpha_or_underscore(name[0]) || name[0] == ':')) return false;
  for (const char c : name) {
    if (!(is_alpha_or_underscore(c) || is_digit(c) || c == ':')) return false;
  }
  return true;
}

bool is_valid_label_name(std::string_view name) noexcept {
  if (name.empty() || !is_alpha_or_underscore(name[0]) || name.starts_with("__")) return false;
  for (const char c : name) {
    if (!(is_alpha_or_underscore(c) || is_digit(c))) return false;
  }
  return true;
}

void PrometheusText::family(std::string_view name, std::string_view help, MetricType type) {
  assert(is_valid_metric_name(name));
  assert(type != MetricType::kCounter || name.ends_with("_total"));
  out_ += "# HELP ";
  out_ += name;
  out_ += ' ';
  out_ += escape_help(help);
  out_ += "\n# TYPE ";
  out_ += name;
  out_ += ' ';
  out_ += to_string(type);
  out_ += '\n';
}

void PrometheusText::begin_sample(std::string_view name, std::string_view suffix, PromLabels labels,
                                  std::string_view le) {
  assert(is_valid_metric_name(name));
  out_ += name;
  out_ += suffix;
  if (labels.size() == 0 && le.empty()) {
    out_ += ' ';
    return;
  }
  out_ += '{';
  bool first = true;
  for (const PromLabel& label : labels) {
    assert(is_valid_label_name(label.name) && label.name != "le");
    if (!first) out_ += ',';
    first = false;
    out_ += label.name;
    out_ += "=\"";
    append_escaped_label_value(out_, label.value);
    out_ += '"';
  }
  if (!le.empty()) {
    if (!first) out_ += ',';
    out_ += "le=\"";
    out_ += le;
    out_ += '"';
  }
  out_ += "} ";
}

void PrometheusText::sample(std::string_view name, PromLabels labels, double value) {
  begin_sample(name, {}, labels);
  append_number(out_, value);
  out_ += '\n';
}

void PrometheusText::sample(std::string_view name, PromLabels labels, std::uint64_t value) {
  begin_sample(name, {}, labels);
  append_uint(out_, value);
  out_ += '\n';
}

void PrometheusText::histogram(std::string_view name, PromLabels labels,
                               std::span<const double> upper_bounds_s,
                               std::span<const std::uint64_t> counts, double sum) {
  assert(counts.size() == upper_bounds_s.size() + 1);
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < upper_bounds_s.size(); ++i) {
    assert(std::isfinite(upper_bounds_s[i]) &&
           (i == 0 || upper_bounds_s[i - 1] < upper_bounds_s[i]));
    cumulative += counts[i];
    begin_sample(name, "_bucket", labels, format_number(upper_bounds_s[i]));
    append_uint(out_, cumulative);
    out_ += '\n';
  }
  if (counts.size() > upper_bounds_s.size()) cumulative += counts[upper_bounds_s.size()];
  begin_sample(name, "_bucket", labels, "+Inf");
  append_uint(out_, cumulative);
  out_ += '\n';
  begin_sample(name, "_sum", labels);
  append_number(out_, sum);
  out_ += '\n';
  begin_sample(name, "_count", labels);
  append_uint(out_, cumulative);
  out_ += '\n';
}

std::string PrometheusText::take() noexcept {
  std::string out = std::move(out_);
  out_.clear();
  return out;
}

}  // namespace hitch::app
