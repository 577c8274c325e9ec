// Shared helpers of the YAML loaders (map, places, scenario): typed field
// access that throws a FieldError naming the file, the line (yaml-cpp Mark)
// and what was expected. Errors never escape the loaders: each catches them
// and returns a LoadError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "marca/maps/geometry.hpp"
#include "marca/maps/result.hpp"

namespace marca::maps::detail {

struct FieldError {
  LoadError error;
};

class YamlDoc {
 public:
  explicit YamlDoc(std::string file) : file_(std::move(file)) {}

  // Loads and parses; syntax errors and missing files become FieldError.
  [[nodiscard]] YAML::Node load() const;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const;
  [[noreturn]] void fail_line(int line, const std::string& what) const;
  [[nodiscard]] int line_of(const YAML::Node& n, int fallback = 0) const;
  [[nodiscard]] const std::string& file() const { return file_; }

  // `map` must be a map; `key` is required unless an accessor with a default is used.
  [[nodiscard]] YAML::Node need(const YAML::Node& map, const char* key) const;
  YAML::Node need_map(const YAML::Node& parent, const YAML::Node& n, const std::string& what) const;

  [[nodiscard]] double number(const YAML::Node& map, const char* key) const;
  [[nodiscard]] double number_or(const YAML::Node& map, const char* key, double fallback) const;
  [[nodiscard]] std::string text(const YAML::Node& map, const char* key) const;
  [[nodiscard]] std::string text_or(const YAML::Node& map, const char* key, const std::string& fallback) const;
  [[nodiscard]] bool flag_or(const YAML::Node& map, const char* key, bool fallback) const;
  [[nodiscard]] Pose2 pose(const YAML::Node& map, const char* key) const;
  [[nodiscard]] Point2 point(const YAML::Node& n, const std::string& what) const;
  [[nodiscard]] std::vector<Point2> points(const YAML::Node& map, const char* key, std::size_t min_count) const;
  // A sequence field; absent -> empty sequence node.
  [[nodiscard]] YAML::Node sequence_or_empty(const YAML::Node& map, const char* key) const;

  // Rejects keys not in `allowed` (a typo must not be silently ignored).
  void only_keys(const YAML::Node& map, std::initializer_list<const char*> allowed, const std::string& where) const;

 private:
  std::string file_;
};

bool as_number(const YAML::Node& n, double& out);

// Folder of `path` joined with `rel` (unless `rel` is absolute).
std::string resolve_relative(const std::string& path, const std::string& rel);

}  // namespace marca::maps::detail
