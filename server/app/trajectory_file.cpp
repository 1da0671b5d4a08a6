#include "trajectory_file.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "hitch/trajectory/import.hpp"

namespace hitch::app {

namespace {

/// The Content-Type an upload of this file would carry ("" lets the body decide).
std::string content_type_of(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".csv") return "text/csv";
  if (ext == ".geojson") return "application/geo+json";
  if (ext == ".json") return "application/json";
  return "";
}

std::string read_file(const std::string& file_path) {
  const std::string what = "--trajectory: cannot read '" + file_path + "'";
  std::error_code ec;
  if (std::filesystem::is_directory(file_path, ec)) {
    throw std::invalid_argument(what + " (a directory)");
  }
  errno = 0;
  std::ifstream in(file_path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw std::invalid_argument(
        what + (err != 0 ? std::string(" (") + std::strerror(err) + ")" : std::string()));
  }
  std::string body;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    body.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (body.size() > kMaxTrajectoryFileBytes) {
      throw std::invalid_argument("--trajectory: '" + file_path + "' is larger than " +
                                  std::to_string(kMaxTrajectoryFileBytes >> 20) + " MiB");
    }
  }
  if (in.bad()) throw std::invalid_argument(what + " (read error)");
  return body;
}

}  // namespace

TrajectoryFile load_trajectory_file(const std::string& file_path,
                                    const trajectory::ImportOptions& options) {
  const std::string body = read_file(file_path);
  const std::filesystem::path p(file_path);
  const std::optional<trajectory::Format> format =
      trajectory::detect_format(content_type_of(p), body);
  // detect_format refuses only unknown media types, and the types above are all known.
  const trajectory::ImportResult r = trajectory::import_trajectory(
      body, format.value_or(trajectory::Format::kCsv), options, p.stem().string());
  if (!r.ok()) {
    const std::size_t total = r.problems.size() + r.omitted_problems;
    std::string message = "--trajectory: '" + file_path + "' was rejected (" +
                          std::to_string(total) + (total == 1 ? " problem" : " problems") + "):";
    for (const trajectory::Problem& problem : r.problems) {
      message += "\n  ";
      if (problem.line) message += "line " + std::to_string(*problem.line) + ": ";
      message += problem.code + ": " + problem.message;
    }
    if (r.omitted_problems > 0) {
      message += "\n  ... and " + std::to_string(r.omitted_problems) + " more";
    }
    throw std::invalid_argument(message);
  }
  return TrajectoryFile{r.trajectory->name, r.trajectory->path};
}

}  // namespace hitch::app
