#include "bounded_json.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace hitch::trajectory::detail {
namespace {

using nlohmann::json;

enum class ArrayKind { kPoints, kSegments, kOther };

/// A container being built.
struct Frame {
  json* node = nullptr;
  bool is_array = false;
  std::string key;  ///< Objects: the key of the value that comes next.
  ArrayKind kind = ArrayKind::kOther;
  std::string name;       ///< The key this container sits under in its parent ("" if none).
  std::size_t count = 0;  ///< Arrays: elements added so far.
  std::size_t limit = 0;  ///< Arrays: most elements accepted.
};

/// Builds a DOM like nlohmann's json_sax_dom_parser, but bounded (see parse_bounded_json).
class BoundedSax {
 public:
  BoundedSax(std::string_view body, const JsonLimits& limits, ProblemList& problems)
      : body_(body), limits_(limits), problems_(problems) {
    max_values_ = 4 * limits.max_points + 16 * limits.max_segments + 100000;
  }

  bool null() { return scalar(json(nullptr)); }
  bool boolean(bool value) { return scalar(json(value)); }
  bool number_integer(json::number_integer_t value) { return scalar(json(value)); }
  bool number_unsigned(json::number_unsigned_t value) { return scalar(json(value)); }
  bool number_float(json::number_float_t value, const json::string_t& text) {
    if (!std::isfinite(value)) return fail("not_finite", "the number " + text + " is not finite");
    return scalar(json(value));
  }
  bool string(json::string_t& value) { return scalar(json(std::move(value))); }
  bool binary(json::binary_t& /*value*/) { return fail("bad_json", "binary values"); }
  bool start_object(std::size_t /*size*/) { return open(false); }
  bool start_array(std::size_t /*size*/) { return open(true); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(json::string_t& key) {
    if (counting_) return true;
    Frame& frame = frames_.back();
    if (frame.node->contains(key)) {
      return fail("bad_json", "duplicate key \"" + key + "\" in the object at " + where());
    }
    frame.key = std::move(key);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const json::exception& error) {
    if (counting_) {
      report_too_many(true);
      return false;
    }
    const std::size_t offset = position > 0 ? position - 1 : 0;
    const std::size_t line = line_of(body_, offset);
    const std::size_t line_start = body_.rfind('\n', offset == 0 ? 0 : offset - 1);
    const std::size_t column =
        line_start == std::string_view::npos || offset == 0 ? offset + 1 : offset - line_start;
    std::string reason = error.what();
    if (const auto at = reason.find("column "); at != std::string::npos) {
      if (const auto colon = reason.find(": ", at); colon != std::string::npos) {
        reason = reason.substr(colon + 2);
      }
    } else if (const auto bracket = reason.find("] "); bracket != std::string::npos) {
      reason = reason.substr(bracket + 2);
    }
    const bool overflow = error.id == 406;
    std::string message = (overflow ? "number out of range at line " : "invalid JSON at line ") +
                          std::to_string(line) + ", column " + std::to_string(column);
    const std::string path = where();
    if (!path.empty()) message += " (in " + path + ")";
    message += ": " + reason;
    // The text around the error (the lexer stops at the first bad character of "NaN").
    const std::size_t from = offset >= last_token.size() ? offset - last_token.size() : 0;
    std::string around(body_.substr(from, last_token.size() + 8));
    std::transform(around.begin(), around.end(), around.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (overflow) {
      message += " (it overflows a double; numbers must be finite)";
    } else if (around.find("nan") != std::string::npos || around.find("inf") != std::string::npos) {
      message += " (JSON has no NaN or Infinity; numbers must be finite)";
    }
    problems_.add(overflow ? "not_finite" : "bad_json", std::move(message), element_index(), line);
    return false;
  }

  [[nodiscard]] bool failed() const noexcept { return failed_; }
  json& root() noexcept { return root_; }

 private:
  bool scalar(json&& value) {
    if (counting_) {
      if (skip_depth_ == 0) ++counted_;
      return true;
    }
    if (!admit()) return !failed_;
    add(std::move(value));
    return true;
  }

  bool open(bool is_array) {
    if (counting_) {
      if (skip_depth_ == 0) ++counted_;
      if (frames_.size() + ++skip_depth_ > limits_.max_depth) return too_deep();
      return true;
    }
    if (frames_.size() + 1 > limits_.max_depth) return too_deep();
    if (!admit()) {
      if (failed_) return false;
      skip_depth_ = 1;  // now inside an element of the counted array
      return true;
    }
    Frame frame;
    frame.is_array = is_array;
    if (!frames_.empty() && !frames_.back().is_array) frame.name = frames_.back().key;
    if (is_array) {
      if (frame.name == "points" || frame.name == "coordinates") {
        frame.kind = ArrayKind::kPoints;
        frame.limit = limits_.max_points;
      } else if (frame.name == "segments") {
        frame.kind = ArrayKind::kSegments;
        frame.limit = limits_.max_segments;
      } else {
        frame.limit = std::max(limits_.max_points, limits_.max_segments);
      }
    }
    frame.node = add(json(is_array ? json::value_t::array : json::value_t::object));
    frames_.push_back(std::move(frame));
    return true;
  }

  bool close() {
    if (counting_) {
      if (skip_depth_ == 0) {
        report_too_many(false);
        return false;
      }
      --skip_depth_;
      return true;
    }
    frames_.pop_back();
    return true;
  }

  /// Counts a new value; false (entering counting mode, or failing) if it is over a limit.
  bool admit() {
    if (++values_ > max_values_) {
      fail("too_large", "the body has more than " + std::to_string(max_values_) +
                            " JSON values; the limits allow no more");
      return false;
    }
    if (frames_.empty() || !frames_.back().is_array) return true;
    Frame& frame = frames_.back();
    if (frame.count < frame.limit) {
      ++frame.count;
      return true;
    }
    counting_ = true;
    counted_ = frame.count + 1;
    return false;
  }

  json* add(json&& value) {
    if (frames_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Frame& frame = frames_.back();
    if (frame.is_array) {
      auto& array = frame.node->get_ref<json::array_t&>();
      array.push_back(std::move(value));
      return &array.back();
    }
    auto& object = frame.node->get_ref<json::object_t&>();
    return &object.insert_or_assign(frame.key, std::move(value)).first->second;
  }

  void report_too_many(bool truncated) {
    const Frame& frame = frames_.back();
    const std::string count = (truncated ? "at least " : "") + std::to_string(counted_);
    if (frame.kind == ArrayKind::kPoints) {
      fail("too_many_points", "the upload has " + count + " points; the limit is " +
                                  std::to_string(frame.limit) + " (max_points)");
    } else if (frame.kind == ArrayKind::kSegments) {
      fail("too_many_segments", "the upload has " + count + " segments; the limit is " +
                                    std::to_string(frame.limit) + " (max_segments)");
    } else {
      fail("too_large", "the array at " + where(false) + " has " + count +
                            " elements; the limit is " + std::to_string(frame.limit));
    }
  }

  bool too_deep() {
    return fail("bad_json", "JSON nested deeper than " + std::to_string(limits_.max_depth) +
                                " levels (at " + where() + ")");
  }

  bool fail(std::string code, std::string message) {
    if (!failed_) problems_.add(std::move(code), std::move(message), element_index());
    failed_ = true;
    return false;
  }

  /// Index of the element being read in frame `i` (the last one added if a child is open).
  std::size_t current_element(std::size_t i) const noexcept {
    const Frame& frame = frames_[i];
    const bool child_open = i + 1 < frames_.size() || (counting_ && skip_depth_ > 0);
    return child_open && frame.count > 0 ? frame.count - 1 : frame.count;
  }

  /// "points[17][0]": the path to where parsing is (without the last array index if
  /// !last_index: the path of the innermost array itself).
  std::string where(bool last_index = true) const {
    std::string path;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Frame& frame = frames_[i];
      if (frame.is_array) {
        if (last_index || i + 1 < frames_.size()) {
          path += '[';
          path += std::to_string(current_element(i));
          path += ']';
        }
      } else if (!frame.key.empty()) {
        if (!path.empty()) path += '.';
        path += frame.key;
      }
    }
    return path.empty() ? "the top level" : path;
  }

  /// The point or segment being read, if inside a points/coordinates/segments array.
  std::optional<std::size_t> element_index() const noexcept {
    for (std::size_t i = frames_.size(); i-- > 0;) {
      if (frames_[i].is_array && frames_[i].kind != ArrayKind::kOther) return current_element(i);
    }
    return std::nullopt;
  }

  std::string_view body_;
  JsonLimits limits_;
  ProblemList& problems_;
  json root_;
  std::vector<Frame> frames_;
  std::size_t values_ = 0;
  std::size_t max_values_ = 0;
  bool failed_ = false;
  bool counting_ = false;       ///< Past an array's limit: only its elements are counted.
  std::size_t counted_ = 0;     ///< Elements of the counted array so far.
  std::size_t skip_depth_ = 0;  ///< Containers open inside the counted array.
};

}  // namespace

std::optional<json> parse_bounded_json(std::string_view body, const JsonLimits& limits,
                                       ProblemList& problems) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    problems.add("bad_json", "the body is empty");
    return std::nullopt;
  }
  BoundedSax sax(body, limits, problems);
  const bool ok = json::sax_parse(body.begin(), body.end(), &sax, json::input_format_t::json,
                                  /*strict=*/true, /*ignore_comments=*/false);
  if (!ok || sax.failed()) {
    if (problems.empty()) problems.add("bad_json", "invalid JSON");
    return std::nullopt;
  }
  return std::move(sax.root());
}

}  // namespace hitch::trajectory::detail
