// The heat terms a scenario can name in heat.terms. A new term is a file in terms/ defining
// ICEDRILL_HEAT_TERM_FACTORY(name) plus one line in term_list.inc. (A self-registering
// static object would be dropped by the linker from the static engine library, so the list is
// explicit.)
#include "heat_term.h"

namespace icedrill::engine::heat {

#define ICEDRILL_HEAT_TERM(name, paper, summary) ICEDRILL_HEAT_TERM_FACTORY(name);
#include "term_list.inc"
#undef ICEDRILL_HEAT_TERM

const std::vector<TermInfo>& term_registry() {
  static const std::vector<TermInfo> registry = {
#define ICEDRILL_HEAT_TERM(name, paper, summary) {#name, &make_##name, paper, summary},
#include "term_list.inc"
#undef ICEDRILL_HEAT_TERM
  };
  return registry;
}

const TermInfo* find_term(std::string_view name) {
  for (const auto& t : term_registry())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace icedrill::engine::heat
