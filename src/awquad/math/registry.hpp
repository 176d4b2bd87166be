#pragma once
/// @file A registry of pluggable parts by name (controllers, guidance laws): name -> factory,
/// parameter schema and a line of documentation. A scenario names a part (e.g. `[controller]
/// kind = "awc"`); the loop builds it through the factory. Names follow the safe-name rule
/// (math/names.hpp). Registration and lookup may happen from any thread; an entry once added
/// is never removed or moved, so a found entry stays valid for the life of the program.
#include <deque>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/params.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad {

template <class Factory>
struct RegistryEntry {
  std::string name;    ///< what a scenario writes, e.g. "awc"
  std::string doc;     ///< one line: what the part is
  PartSchema params;  ///< its [<part>.params] keys
  Factory make;
};

template <class Factory>
class Registry {
 public:
  using Entry = RegistryEntry<Factory>;
  /// `what` names the kind of part in messages ("controller").
  explicit Registry(std::string what) : what_(std::move(what)) {}

  /// Adds an entry; throws InputError for a name that is not a safe name, a name already
  /// registered, a parameter name that is not safe, or a default outside its range.
  void add(Entry e) {
    require_safe_name(what_ + " name", e.name);
    for (const PartParam& p : e.params) {
      require_safe_name(what_ + " \"" + e.name + "\" parameter name", p.name);
      if (!(p.min <= p.default_value && p.default_value <= p.max))
        throw InputError(what_ + " \"" + e.name + "\" parameter " + p.name + ": default " +
                         format_value(p.default_value) + " outside its range [" +
                         format_value(p.min) + ", " + format_value(p.max) + "]");
    }
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& x : entries_)
      if (x.name == e.name)
        throw InputError(what_ + " \"" + user_text(e.name) + "\" is already registered");
    entries_.push_back(std::move(e));
  }
  /// The entry named `name`, or nullptr.
  const Entry* get(std::string_view name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& x : entries_)
      if (x.name == name) return &x;
    return nullptr;
  }
  /// The entry named `name`; throws InputError "<field> = "<name>": expected one of ...; did
  /// you mean ...?" when there is none.
  const Entry& find(std::string_view field, std::string_view name) const {
    if (const Entry* e = get(name)) return *e;
    const std::vector<std::string> valid = names();
    std::string list;
    for (const std::string& n : valid) list += (list.empty() ? "\"" : ", \"") + n + "\"";
    throw InputError(std::string(field) + " = \"" + user_text(name) + "\": expected a registered " +
                     what_ + ", one of " + list + did_you_mean(name, valid));
  }
  /// Registered names, in order of registration.
  std::vector<std::string> names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const Entry& x : entries_) out.push_back(x.name);
    return out;
  }

 private:
  std::string what_;
  mutable std::mutex mutex_;
  std::deque<Entry> entries_;
};

}  // namespace awquad
