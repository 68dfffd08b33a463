#include "heat_term.h"

#include <algorithm>
#include <sstream>

#include "icedrill/core/error.h"

namespace icedrill::engine::heat {

bool LaneSettings::has_term(std::string_view t) const {
  return std::find(terms.begin(), terms.end(), t) != terms.end();
}

int Ledger::add(std::string name, Kind kind) {
  names_.push_back(std::move(name));
  kinds_.push_back(kind);
  values_.push_back(LaneRow::Zero(lanes_));
  return size() - 1;
}

LaneRow Ledger::total(Kind kind) const {
  LaneRow sum = LaneRow::Zero(lanes_);
  for (int i = 0; i < size(); ++i)
    if (kinds_[static_cast<std::size_t>(i)] == kind) sum += value(i);
  return sum;
}

const core::Json* TermSetup::params(int lane) const {
  const auto& doc = lanes[static_cast<std::size_t>(lane)].doc;
  const auto heat = doc.find("heat");
  if (heat == doc.end() || !heat->is_object()) return nullptr;
  const auto it = heat->find(name);
  if (it == heat->end()) return nullptr;
  return &*it;
}

std::string TermSetup::where(int lane) const {
  return lanes[static_cast<std::size_t>(lane)].where + ": heat." + name;
}

void TermSetup::check_keys(std::initializer_list<std::string_view> allowed) const {
  for (int l = 0; l < lane_count(); ++l) {
    const core::Json* p = params(l);
    if (!p) continue;
    if (!p->is_object())
      throw core::InputError("heat." + name + " must be an object of parameters", where(l),
                             "write {\"key\": value, ...}");
    core::check_known_keys(*p, allowed, where(l));
  }
}

LaneRow TermSetup::number(const std::string& key, double fallback, double lo, double hi) const {
  LaneRow out(lane_count());
  for (int l = 0; l < lane_count(); ++l) {
    const core::Json* p = params(l);
    const double v = p ? core::number_or(*p, key, fallback, where(l)) : fallback;
    if (!(v >= lo && v <= hi)) {
      std::ostringstream msg;
      msg << "heat." << name << "." << key << " = " << v << " is out of range";
      std::ostringstream todo;
      todo << "give a value in [" << lo << ", " << hi << "]";
      throw core::InputError(msg.str(), where(l), todo.str());
    }
    out(l) = v;
  }
  return out;
}

int TermSetup::bit_elements() const {
  const LaneRow n = number("elements", 1, 1, geom.elements);
  for (int l = 0; l < lane_count(); ++l) {
    if (n(l) != n(0))
      throw core::InputError("heat." + name + ".elements differs between lanes", where(l),
                             "give every lane the same number of bit elements");
  }
  return static_cast<int>(n(0));
}

std::vector<std::string> TermSetup::text(const std::string& key, const std::string& fallback,
                                         std::initializer_list<std::string_view> allowed) const {
  std::vector<std::string> out;
  for (int l = 0; l < lane_count(); ++l) {
    const core::Json* p = params(l);
    std::string v = p ? core::string_or(*p, key, fallback, where(l)) : fallback;
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw core::InputError("heat." + name + "." + key + " = '" + v + "' is not known", where(l),
                             "use one of " + list);
    }
    out.push_back(std::move(v));
  }
  return out;
}

LaneRow TermSetup::flag(const std::string& key, bool fallback) const {
  LaneRow out(lane_count());
  for (int l = 0; l < lane_count(); ++l) {
    const core::Json* p = params(l);
    bool v = fallback;
    if (p && p->contains(key)) {
      const auto& j = (*p)[key];
      if (!j.is_boolean())
        throw core::InputError("heat." + name + "." + key + " must be true or false", where(l),
                               "write true or false");
      v = j.get<bool>();
    }
    out(l) = v ? 1.0 : 0.0;
  }
  return out;
}

}  // namespace icedrill::engine::heat
