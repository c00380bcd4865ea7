// Navigation data merged over the server's files and the sources on rt/canyon/nav
// (nav_sources.h).
#include "canyon/server/nav_sources.h"

#include <iterator>
#include <utility>

namespace canyon::server {

NavSources::NavSources(gnss::NavData files)
    : files_(std::move(files)), merged_(std::make_shared<const gnss::NavData>(files_)) {}

void NavSources::Update(const std::string& source_id, gnss::NavData nav) {
  const bool known = by_source_.count(source_id) > 0;
  by_source_[source_id] = std::move(nav);
  auto merged = std::make_shared<gnss::NavData>();
  if (!known && std::prev(by_source_.end())->first == source_id) {
    // A new source after every other one (in id order): the merge so far plus it gives the
    // same as merging everything again.
    *merged = *merged_;
    merged->Merge(by_source_[source_id]);
  } else {
    *merged = files_;
    for (const auto& [id, set] : by_source_) merged->Merge(set);
  }
  merged_ = std::move(merged);
}

}  // namespace canyon::server
