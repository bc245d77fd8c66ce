// Strict reading of a JSON config: every value is read through here, with a
// dotted key path, type and range checks, and a final check that no key was
// left unread (so a typo is an error, never a silently ignored setting).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "quicksand/types.hpp"

namespace qs {

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string path);

  bool has(const std::string& key) const;
  double number(const std::string& key, double fallback, double lo, double hi);
  std::optional<double> optional_number(const std::string& key, double lo, double hi);
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
  std::optional<std::int64_t> optional_integer(const std::string& key, std::int64_t lo, std::int64_t hi);
  std::string string(const std::string& key, const std::string& fallback);
  bool boolean(const std::string& key, bool fallback);
  std::vector<double> numbers(const std::string& key, std::size_t size, double lo, double hi);
  // Array of numbers or nulls (null = not given), fixed size.
  std::vector<std::optional<double>> optional_numbers(const std::string& key, std::size_t size,
                                                      double lo, double hi);
  // Sub-object; an absent key gives an empty object.
  JsonReader object(const std::string& key);
  // Any JSON value, stored verbatim (e.g. free-form metadata).
  nlohmann::json raw(const std::string& key);
  // Throws naming the first key that was never read.
  void finish() const;

  std::string where(const std::string& key) const { return path_.empty() || key.empty() ? path_ + key : path_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  const nlohmann::json* find(const std::string& key);
  nlohmann::json empty_;
  const nlohmann::json& j_;
  std::string path_;
  std::set<std::string> used_;
};

// Strict parsing (comments allowed): malformed JSON, a number out of double
// range ("1e999"), a duplicate key, nesting deeper than 64 levels or a file
// over 16 MiB is a qs::Error naming `name` (the file's path).
nlohmann::json parse_json_text(const std::string& text, const std::string& name);
nlohmann::json parse_json_file(const std::string& path);

}  // namespace qs
