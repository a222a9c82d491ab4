// Finds an object key given twice while nlohmann::json parses, which it
// would otherwise resolve silently (to the last one). Internal: not installed.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rtaccel::io::detail {

class DuplicateKeyFinder {
 public:
  // The parser callback; the parser copies it, so it refers to this finder.
  auto callback() {
    return [this](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
      on_event(event, parsed);
      return true;
    };
  }
  // The first key an object held twice; empty when none.
  const std::string& duplicate() const { return duplicate_; }
  bool found() const { return found_; }

 private:
  void on_event(nlohmann::json::parse_event_t event, const nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys_.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys_.empty()) keys_.pop_back();
    } else if (event == Event::key && !keys_.empty() && parsed.is_string()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      std::vector<std::string>& seen = keys_.back();
      if (!found_ && std::find(seen.begin(), seen.end(), key) != seen.end()) {
        found_ = true;
        duplicate_ = key;
      }
      seen.push_back(key);
    }
  }

  std::vector<std::vector<std::string>> keys_;  // per open object, the keys so far
  bool found_ = false;
  std::string duplicate_;
};

}  // namespace rtaccel::io::detail
