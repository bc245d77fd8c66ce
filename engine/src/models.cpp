#include "quicksand/models.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quicksand/contact/registry.hpp"
#include "quicksand/control/registry.hpp"
#include "quicksand/measure/registry.hpp"

namespace qs {

namespace {

struct Entry {
  std::string name, description;
  std::vector<std::string> rate_keys = {};  // a loading's strain-rate keys (others: none)
};

std::vector<std::string> split_keys(const char* list) {
  std::vector<std::string> out;
  std::string key;
  for (const char* c = list;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!key.empty()) out.push_back(key);
      key.clear();
      if (*c == '\0') return out;
    } else if (*c != ' ') {
      key += *c;
    }
  }
}

template <class... Laws>
std::vector<Entry> entries(LawList<Laws...>) {
  return {Entry{Laws::name, Laws::description}...};
}

struct Kind {
  const char* key;    // the config key that names one
  const char* title;
  std::vector<Entry> entries;
  bool has_default = true;
};

std::vector<Kind> kinds() {
  std::vector<Entry> loadings;
  for (const auto& l : LoadingSpec::registered()) loadings.push_back({l.name, l.description, split_keys(l.rate_keys)});
  std::vector<Entry> measurements;
  for (const auto& [name, description] : registered_measurements()) measurements.push_back({name, description});
  return {{"contact.normal", "normal laws", entries(NormalLaws{})},
          {"contact.damping", "damping laws", entries(DampingLaws{})},
          {"contact.tangential", "tangential laws", entries(TangentialLaws{})},
          {"control.type", "loadings", loadings},
          {"measure", "measurements", measurements, false}};
}

}  // namespace

int models_command(bool json) {
  if (json) {
    nlohmann::json out = nlohmann::json::object();
    for (const Kind& k : kinds()) {
      nlohmann::json list = nlohmann::json::array();
      for (const Entry& e : k.entries) {
        nlohmann::json entry = {{"name", e.name}, {"description", e.description}};
        if (std::string(k.key) == "control.type") entry["rate_keys"] = e.rate_keys;
        list.push_back(entry);
      }
      out[k.key] = list;
    }
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
  }
  for (const Kind& k : kinds()) {
    std::printf("%s (%s%s):\n", k.title, k.key, k.has_default ? "; the first is the default" : ", any of them");
    for (const Entry& e : k.entries) std::printf("  %-20s %s\n", e.name.c_str(), e.description.c_str());
  }
  return 0;
}

}  // namespace qs
