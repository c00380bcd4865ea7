#include "canyon/agent/solution_collector.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "canyon/dds/validate.h"

namespace canyon::agent {

std::optional<std::size_t> MethodIndex(std::string_view method) {
  const std::optional<methods::Method> m = methods::MethodFromString(method);
  if (!m) return std::nullopt;
  return methods::Index(*m);
}

std::unique_ptr<SolutionCollector> SolutionCollector::Open(
    const std::string& dir,
    const std::string& agent_id,
    const std::vector<std::string>& info_lines,
    std::string* error) {
  std::unique_ptr<SolutionCollector> c(new SolutionCollector());
  c->agent_id_ = agent_id;
  for (std::size_t i = 0; i < kNumMethods; ++i) {
    const std::string method(methods::kMethodTable[i].name);
    File& f = c->files_[i];
    f.path = (std::filesystem::path(dir) / (agent_id + "-" + method + ".pos")).string();
    f.out.open(f.path, std::ios::binary | std::ios::trunc);
    if (!f.out) {
      *error = f.path + ": cannot write: " + std::strerror(errno);
      return nullptr;
    }
    f.writer = std::make_unique<gnss::PosWriter>(f.out);
    std::vector<std::string> info = info_lines;
    info.push_back("receiver  : " + agent_id);
    info.push_back("method    : " + method);
    f.writer->WriteHeader(info);
    f.out.flush();
    if (!f.out) {
      *error = f.path + ": cannot write";
      return nullptr;
    }
  }
  return c;
}

void SolutionCollector::Add(const msg::Solution& sample) {
  ++counts_.received;
  if (sample.agent_id().to_string() != agent_id_) {
    ++counts_.other_agents;
    return;
  }
  if (std::string bad = dds::ValidateSolution(sample); !bad.empty()) {
    ++counts_.invalid;
    counts_.last_invalid = std::move(bad);
    return;
  }
  ++counts_.accepted;
  for (const dds::AgentSolution& one : dds::SolutionsFromMessage(sample)) {
    // ValidateSolution knows the method.
    const std::size_t m = *MethodIndex(one.method);
    if (!seen_[m].insert(one.solution.time.ns()).second) {
      ++counts_.duplicates;
      continue;
    }
    if (!one.has_position) {
      ++counts_.without_position;
      continue;
    }
    File& f = files_[m];
    f.writer->Write(one.solution);
    f.out.flush();
    if (!f.out && write_error_.empty()) write_error_ = f.path;
    ++counts_.written;
    ++counts_.written_by_method[m];
  }
}

bool SolutionCollector::Complete(const gnss::GpsTime& time) const {
  for (const auto& times : seen_) {
    if (!times.contains(time.ns())) return false;
  }
  return true;
}

std::string SolutionCollector::Close() {
  for (File& f : files_) {
    if (!f.out.is_open()) continue;
    f.out.close();
    if (!f.out && write_error_.empty()) write_error_ = f.path;
  }
  return write_error_;
}

}  // namespace canyon::agent
