#include "canyon/methods/method.h"

namespace canyon::methods {
namespace {

constexpr bool TableInEnumOrder() {
  for (std::size_t i = 0; i < kNumMethods; ++i) {
    if (static_cast<std::size_t>(kMethodTable[i].method) != i) return false;
  }
  return true;
}
static_assert(TableInEnumOrder(), "kMethodTable: one row per Method, in the enum's order");

}  // namespace

std::optional<Method> MethodFromString(std::string_view name) {
  for (const MethodInfo& m : kMethodTable) {
    if (m.name == name) return m.method;
  }
  return std::nullopt;
}

std::vector<Method> AllMethods() {
  std::vector<Method> out;
  for (const MethodInfo& m : kMethodTable) out.push_back(m.method);
  return out;
}

std::string MethodNames(std::string_view separator) {
  std::string s;
  for (const MethodInfo& m : kMethodTable) {
    if (!s.empty()) s += separator;
    s += m.name;
  }
  return s;
}

}  // namespace canyon::methods
