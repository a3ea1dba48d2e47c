// ReadCache: replies of the expensive listings (/api/points, /api/fits) kept until the data under
// them changes. Every state change that can alter them calls invalidate() after it committed; a
// reader takes the version before it queries, so a reply computed during a change is filed under
// the old version and never served after it.
#pragma once
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace sj::server {

struct CachedReply {
  std::string content_type;
  std::string body;
};

class ReadCache {
 public:
  explicit ReadCache(size_t max_entries = 512) : max_entries_(max_entries) {}

  uint64_t version() const {
    std::lock_guard lock(mu_);
    return version_;
  }
  void invalidate() {
    std::lock_guard lock(mu_);
    ++version_;
    entries_.clear();
  }
  std::optional<CachedReply> get(const std::string& key) const {
    std::lock_guard lock(mu_);
    auto it = entries_.find(key);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }
  // Files `reply` under `key` if nothing changed since `version` was read.
  void put(const std::string& key, uint64_t version, CachedReply reply) {
    std::lock_guard lock(mu_);
    if (version != version_) return;
    if (entries_.size() >= max_entries_) entries_.clear();  // many distinct queries: start over
    entries_[key] = std::move(reply);
  }

 private:
  mutable std::mutex mu_;
  uint64_t version_ = 0;
  size_t max_entries_;
  std::map<std::string, CachedReply> entries_;
};

}  // namespace sj::server
