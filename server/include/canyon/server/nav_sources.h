// The navigation data the live server solves with: its files (`canyon server --nav`) merged
// with the latest set of every source on rt/canyon/nav (an agent, a file replayer), in source
// id order (docs/live.md, "Navigation data").
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>

#include "canyon/gnss/ephemeris.h"

namespace canyon::server {

class NavSources {
 public:
  // `files`: what the server read itself (may be empty).
  explicit NavSources(gnss::NavData files = {});

  // The latest set of `source_id` (validated by the caller): it replaces the source's previous
  // one. The merge of every source then: gnss::NavData::Merge, ephemerides deduplicated, the
  // header parameters (Klobuchar, leap seconds) of the first that has them (files first,
  // then sources by id).
  void Update(const std::string& source_id, gnss::NavData nav);

  // The merged data; a new object after every Update (callers may keep the old one).
  std::shared_ptr<const gnss::NavData> merged() const { return merged_; }
  std::size_t num_sources() const { return by_source_.size(); }
  bool empty() const { return merged_->NumEphemerides() == 0; }

 private:
  gnss::NavData files_;
  std::map<std::string, gnss::NavData> by_source_;
  std::shared_ptr<const gnss::NavData> merged_;
};

}  // namespace canyon::server
