// Typed YAML field access with file:line errors, shared by all loaders.
#include "marca/maps/yaml_util.hpp"

#include <cmath>
#include <filesystem>

namespace marca::maps::detail {

YAML::Node YamlDoc::load() const {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file_, ec)) fail_line(0, "cannot open file (missing or not a regular file)");
  try {
    YAML::Node root = YAML::LoadFile(file_);
    if (!root.IsMap()) fail_line(line_of(root), "expected a YAML map at the top level");
    return root;
  } catch (const YAML::Exception& e) {
    fail_line(e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML syntax error: " + e.msg);
  }
}

void YamlDoc::fail(const YAML::Node& at, const std::string& what) const { fail_line(line_of(at), what); }

void YamlDoc::fail_line(int line, const std::string& what) const { throw FieldError{LoadError{file_, line, what}}; }

int YamlDoc::line_of(const YAML::Node& n, int fallback) const {
  if (!n.IsDefined()) return fallback;
  const auto m = n.Mark();
  return m.line >= 0 ? m.line + 1 : fallback;
}

YAML::Node YamlDoc::need(const YAML::Node& map, const char* key) const {
  if (!map.IsMap()) fail(map, std::string("expected a map with '") + key + "'");
  YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) fail(map, std::string("missing required field '") + key + "'");
  return n;
}

YAML::Node YamlDoc::need_map(const YAML::Node& parent, const YAML::Node& n, const std::string& what) const {
  if (!n.IsMap()) fail_line(line_of(n, line_of(parent)), what + " must be a map");
  return n;
}

bool as_number(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  if (!YAML::convert<double>::decode(n, out)) return false;
  return std::isfinite(out);
}

double YamlDoc::number(const YAML::Node& map, const char* key) const {
  const YAML::Node n = need(map, key);
  double v = 0.0;
  if (!as_number(n, v)) fail(n, std::string("'") + key + "' must be a number");
  return v;
}

double YamlDoc::number_or(const YAML::Node& map, const char* key, double fallback) const {
  if (!map[key].IsDefined() || map[key].IsNull()) return fallback;
  return number(map, key);
}

std::string YamlDoc::text(const YAML::Node& map, const char* key) const {
  const YAML::Node n = need(map, key);
  if (!n.IsScalar()) fail(n, std::string("'") + key + "' must be a string");
  const std::string s = n.Scalar();
  if (s.empty()) fail(n, std::string("'") + key + "' must not be empty");
  return s;
}

std::string YamlDoc::text_or(const YAML::Node& map, const char* key, const std::string& fallback) const {
  if (!map[key].IsDefined() || map[key].IsNull()) return fallback;
  return text(map, key);
}

bool YamlDoc::flag_or(const YAML::Node& map, const char* key, bool fallback) const {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (n.IsScalar()) {
    bool b = false;
    if (YAML::convert<bool>::decode(n, b)) return b;
    if (n.Scalar() == "0") return false;
    if (n.Scalar() == "1") return true;
  }
  fail(n, std::string("'") + key + "' must be true or false (or 1 / 0)");
}

Pose2 YamlDoc::pose(const YAML::Node& map, const char* key) const {
  const YAML::Node n = need(map, key);
  Pose2 p;
  if (!n.IsSequence() || n.size() != 3 || !as_number(n[0], p.x_m) || !as_number(n[1], p.y_m) ||
      !as_number(n[2], p.theta_rad)) {
    fail(n, std::string("'") + key + "' must be a sequence of 3 numbers [x, y, theta]");
  }
  return p;
}

Point2 YamlDoc::point(const YAML::Node& n, const std::string& what) const {
  Point2 p;
  if (!n.IsSequence() || n.size() != 2 || !as_number(n[0], p.x_m) || !as_number(n[1], p.y_m)) {
    fail(n, what + " must be a point [x, y] of 2 numbers");
  }
  return p;
}

std::vector<Point2> YamlDoc::points(const YAML::Node& map, const char* key, std::size_t min_count) const {
  const YAML::Node n = need(map, key);
  if (!n.IsSequence() || n.size() < min_count) {
    fail(n, std::string("'") + key + "' must be a sequence of at least " + std::to_string(min_count) +
                " points [[x, y], ...]");
  }
  std::vector<Point2> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(point(n[i], std::string("'") + key + "' entry " + std::to_string(i)));
  return out;
}

YAML::Node YamlDoc::sequence_or_empty(const YAML::Node& map, const char* key) const {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Sequence);
  if (!n.IsSequence()) fail(n, std::string("'") + key + "' must be a sequence (a YAML list)");
  return n;
}

void YamlDoc::only_keys(const YAML::Node& map, std::initializer_list<const char*> allowed,
                        const std::string& where) const {
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(kv.first, "unknown field '" + k + "' in " + where + " (expected one of: " + list + ")");
    }
  }
}

std::string resolve_relative(const std::string& path, const std::string& rel) {
  const std::filesystem::path r(rel);
  if (r.is_absolute()) return rel;
  return (std::filesystem::path(path).parent_path() / r).lexically_normal().string();
}

}  // namespace marca::maps::detail
