#include "toml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace silodem::scene::detail {

std::size_t editDistance(std::string_view a, std::string_view b) {
  auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string closestMatch(std::string_view word, const std::vector<std::string_view>& candidates) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (auto c : candidates) {
    const std::size_t dist = editDistance(word, c);
    // About one edit per three characters: catches typos without suggesting unrelated keys.
    const std::size_t allowed = std::max<std::size_t>(1, std::max(word.size(), c.size()) / 3);
    if (dist <= allowed && dist < bestDistance) {
      bestDistance = dist;
      best = std::string(c);
    }
  }
  return best;
}

std::string typeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

SourceLocation Source::at(const toml::source_region& region) const {
  SourceLocation loc;
  // A value put in by --set names the option instead of a line of the file.
  if (region.path && *region.path != file_) return {*region.path, 0, 0};
  loc.file = file_;
  loc.line = static_cast<int>(region.begin.line);
  loc.column = static_cast<int>(region.begin.column);
  return loc;
}

std::string lineOf(const SourceLocation& where) { return "line " + std::to_string(where.line); }

namespace {
std::string unitSuffix(std::string_view unit) {
  std::string s;
  if (!unit.empty()) s.append(" (").append(unit).append(")");
  return s;
}
// " kg/m³" or nothing. Built by append: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
std::string unitAfter(std::string_view unit) {
  std::string s;
  if (!unit.empty()) s.append(" ").append(unit);
  return s;
}
}  // namespace

double numberOf(const Source& src, const toml::node& node, std::string_view label, std::string_view unit) {
  double x = 0.0;
  if (auto i = node.as_integer()) {
    x = static_cast<double>(i->get());
  } else if (auto f = node.as_floating_point()) {
    x = f->get();
  } else {
    src.fail(src.at(node), std::string(label) + " must be a number" + unitSuffix(unit) + ", got " + typeName(node));
  }
  if (!std::isfinite(x))
    src.fail(src.at(node),
             std::string(label) + " must be a finite number" + unitSuffix(unit) + ", got " + formatNumber(x));
  return x;
}

Vec3 vec3Of(const Source& src, const toml::node& node, std::string_view label, std::string_view unit) {
  const auto* arr = node.as_array();
  if (!arr)
    src.fail(src.at(node),
             std::string(label) + " must be an array of 3 numbers" + unitSuffix(unit) + ", got " + typeName(node));
  if (arr->size() != 3)
    src.fail(src.at(node), std::string(label) + " must be an array of 3 numbers" + unitSuffix(unit) +
                               ", got an array of " + std::to_string(arr->size()) +
                               (arr->size() == 1 ? " element" : " elements"));
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i)
    v[static_cast<Eigen::Index>(i)] =
        numberOf(src, (*arr)[i], std::string(label) + "[" + std::to_string(i) + "]", unit);
  return v;
}

std::string stringOf(const Source& src, const toml::node& node, std::string_view label) {
  const auto* s = node.as_string();
  if (!s) src.fail(src.at(node), std::string(label) + " must be a string, got " + typeName(node));
  return s->get();
}

SourceLocation TableReader::where() const { return src_->at(*table_); }

SourceLocation TableReader::whereValue(std::string_view key) const {
  if (const auto* n = table_->get(key)) return src_->at(*n);
  return where();
}

SourceLocation TableReader::whereKey(std::string_view key) const {
  const auto it = table_->find(key);
  if (it == table_->end()) return where();
  return src_->at(it->first.source());
}

void TableReader::allowOnly(std::initializer_list<std::string_view> allowed) const {
  const std::vector<std::string_view> known(allowed);
  // Report the first unknown key in file order, not in the table's (sorted) order.
  const toml::key* first = nullptr;
  for (auto&& [k, v] : *table_) {
    if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
    const auto& b = k.source().begin;
    if (!first || b.line < first->source().begin.line ||
        (b.line == first->source().begin.line && b.column < first->source().begin.column))
      first = &k;
  }
  if (!first) return;
  std::string message = "unknown key '" + std::string(first->str()) + "' in " + name_;
  const std::string suggestion = closestMatch(first->str(), known);
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  message += " (allowed: ";
  for (std::size_t i = 0; i < known.size(); ++i) message += (i ? ", " : "") + std::string(known[i]);
  message += ")";
  src_->fail(src_->at(first->source()), message);
}

void TableReader::missing(std::string_view key, std::string_view detail) const {
  std::string message = name_ + " is missing required key '" + std::string(key) + "'";
  if (!detail.empty()) message += " (" + std::string(detail) + ")";
  src_->fail(where(), message);
}

const toml::node& TableReader::require(std::string_view key, std::string_view detail) const {
  const auto* n = table_->get(key);
  if (!n) missing(key, detail);
  return *n;
}

double TableReader::number(std::string_view key, std::string_view unit) const {
  return numberOf(*src_, require(key, unit.empty() ? "a number" : "a number in " + std::string(unit)), label(key),
                  unit);
}

double TableReader::number(std::string_view key, std::string_view unit, double fallback) const {
  const auto* n = table_->get(key);
  return n ? numberOf(*src_, *n, label(key), unit) : fallback;
}

std::optional<double> TableReader::optionalNumber(std::string_view key, std::string_view unit) const {
  const auto* n = table_->get(key);
  if (!n) return std::nullopt;
  return numberOf(*src_, *n, label(key), unit);
}

double TableReader::positive(std::string_view key, std::string_view unit) const {
  const double x = number(key, unit);
  if (!(x > 0)) fail(key, label(key) + " must be > 0" + unitAfter(unit) + ", got " + formatNumber(x, 6));
  return x;
}

double TableReader::nonNegative(std::string_view key, std::string_view unit, double fallback) const {
  const double x = number(key, unit, fallback);
  if (x < 0) fail(key, label(key) + " must be >= 0" + unitAfter(unit) + ", got " + formatNumber(x, 6));
  return x;
}

Vec3 TableReader::vec3(std::string_view key, std::string_view unit) const {
  return vec3Of(*src_, require(key, "[x, y, z] in " + std::string(unit)), label(key), unit);
}

Vec3 TableReader::vec3(std::string_view key, std::string_view unit, const Vec3& fallback) const {
  const auto* n = table_->get(key);
  return n ? vec3Of(*src_, *n, label(key), unit) : fallback;
}

std::string TableReader::string(std::string_view key) const {
  return stringOf(*src_, require(key, "a string"), label(key));
}

std::string TableReader::string(std::string_view key, std::string_view fallback) const {
  const auto* n = table_->get(key);
  return n ? stringOf(*src_, *n, label(key)) : std::string(fallback);
}

bool TableReader::boolean(std::string_view key, bool fallback) const {
  const auto* n = table_->get(key);
  if (!n) return fallback;
  const auto* b = n->as_boolean();
  if (!b) src_->fail(src_->at(*n), label(key) + " must be true or false, got " + typeName(*n));
  return b->get();
}

std::int64_t TableReader::integer(std::string_view key) const {
  const auto& n = require(key, "an integer");
  const auto* i = n.as_integer();
  if (!i) src_->fail(src_->at(n), label(key) + " must be an integer, got " + typeName(n));
  return i->get();
}

std::int64_t TableReader::integer(std::string_view key, std::int64_t fallback) const {
  return has(key) ? integer(key) : fallback;
}

TableReader TableReader::subTable(std::string_view key, std::string name, std::string prefix) const {
  const auto& n = require(key, "a table");
  const auto* t = n.as_table();
  if (!t) src_->fail(src_->at(n), label(key) + " must be a table { ... }, got " + typeName(n));
  return TableReader(*src_, *t, std::move(name), std::move(prefix));
}

const toml::array& TableReader::array(std::string_view key, std::string_view what) const {
  const auto& n = require(key, what);
  const auto* a = n.as_array();
  if (!a) src_->fail(src_->at(n), label(key) + " must be " + std::string(what) + ", got " + typeName(n));
  return *a;
}

toml::table parseTomlFile(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path, 0, 0}, "cannot open " + std::string(what));
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return toml::parse(text.str(), std::string_view(path));
  } catch (const toml::parse_error& e) {
    SourceLocation where{path, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)};
    throw InputError(where, "TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace silodem::scene::detail
