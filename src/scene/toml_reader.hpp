#pragma once
// Internal to the scene module: typed, located access to toml++ tables. Every failure throws
// InputError at the offending value (or key, or the table that lacks a key).
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/core/vec3.hpp"
#include "format.hpp"
#include "toml.hpp"

namespace silodem::scene::detail {

// Optimal-string-alignment distance (Levenshtein plus adjacent swaps), case-insensitive.
std::size_t editDistance(std::string_view a, std::string_view b);
// The closest candidate if it is close enough to be a plausible typo, else empty.
std::string closestMatch(std::string_view word, const std::vector<std::string_view>& candidates);
// "a string", "an integer", "a float", ...
std::string typeName(const toml::node& node);

class Source {
 public:
  explicit Source(std::string file) : file_(std::move(file)) {}
  SourceLocation at(const toml::source_region& region) const;
  SourceLocation at(const toml::node& node) const { return at(node.source()); }
  [[noreturn]] void fail(const SourceLocation& where, const std::string& message) const {
    throw InputError(where, message);
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// A whole TOML file other than a scene (the cost model, the study findings): InputError if it cannot be
// opened ("cannot open `what`") or at the syntax error.
toml::table parseTomlFile(const std::string& path, std::string_view what);

// "line 12" for messages that refer to another place in the same file.
std::string lineOf(const SourceLocation& where);

// Reads the value `node` as a number (integers accepted); `label` and `unit` name it in messages.
double numberOf(const Source& src, const toml::node& node, std::string_view label, std::string_view unit);
Vec3 vec3Of(const Source& src, const toml::node& node, std::string_view label, std::string_view unit);
std::string stringOf(const Source& src, const toml::node& node, std::string_view label);

// One table being read. `name` names the table in messages ("[simulation]", "domain"); `prefix` is put
// before key names in value messages ("domain." gives "domain.min must be ...").
class TableReader {
 public:
  TableReader(const Source& src, const toml::table& table, std::string name, std::string prefix = "")
      : src_(&src), table_(&table), name_(std::move(name)), prefix_(std::move(prefix)) {}

  const Source& source() const { return *src_; }
  const toml::table& table() const { return *table_; }
  const std::string& name() const { return name_; }
  std::string label(std::string_view key) const { return prefix_ + std::string(key); }

  SourceLocation where() const;
  // Location of a present key's value / of the key itself.
  SourceLocation whereValue(std::string_view key) const;
  SourceLocation whereKey(std::string_view key) const;
  bool has(std::string_view key) const { return table_->contains(key); }
  const toml::node* find(std::string_view key) const { return table_->get(key); }

  // Throws at the first key not in `allowed`, suggesting the nearest allowed one.
  void allowOnly(std::initializer_list<std::string_view> allowed) const;
  [[noreturn]] void missing(std::string_view key, std::string_view detail = {}) const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const {
    src_->fail(whereValue(key), message);
  }

  const toml::node& require(std::string_view key, std::string_view detail = {}) const;
  double number(std::string_view key, std::string_view unit) const;
  double number(std::string_view key, std::string_view unit, double fallback) const;
  std::optional<double> optionalNumber(std::string_view key, std::string_view unit) const;
  // Required, must be > 0 / >= 0.
  double positive(std::string_view key, std::string_view unit) const;
  double nonNegative(std::string_view key, std::string_view unit, double fallback) const;
  Vec3 vec3(std::string_view key, std::string_view unit) const;
  Vec3 vec3(std::string_view key, std::string_view unit, const Vec3& fallback) const;
  std::string string(std::string_view key) const;
  std::string string(std::string_view key, std::string_view fallback) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::int64_t integer(std::string_view key) const;
  std::int64_t integer(std::string_view key, std::int64_t fallback) const;
  // A required sub-table; `name` and `prefix` as for the constructor.
  TableReader subTable(std::string_view key, std::string name, std::string prefix) const;
  const toml::array& array(std::string_view key, std::string_view what) const;

 private:
  const Source* src_;
  const toml::table* table_;
  std::string name_;
  std::string prefix_;
};

}  // namespace silodem::scene::detail
