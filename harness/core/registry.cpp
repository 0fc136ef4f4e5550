#include "harness/core/registry.hpp"

#include <algorithm>
#include <cstring>

#include "harness/core/build_options.hpp"

namespace fb {

json ComponentInfo::to_json() const {
  json j{{"name", name}, {"kind", kind}, {"doc", doc}, {"origin", origin}, {"params", params.to_json()}};
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::string ComponentRef::key() const { return name + params.values().dump(); }

void Registry::add_entry(ComponentInfo info, std::type_index type, const char* what, std::any factory, Erased erased) {
  auto key = std::make_pair(info.kind, info.name);
  if (!adding_origin_.empty()) {
    if (entries_.count(key))
      throw InputError(adding_origin_, "registers " + info.kind + " '" + info.name + "', which already exists (" +
                                           entries_.at(key).info.origin + ")");
    info.origin = adding_origin_;
    added_.push_back(info.kind + " " + info.name);
  }
  if (entries_.count(key)) throw std::logic_error("component registered twice: " + info.kind + " " + info.name);
  entries_.emplace(std::move(key), Entry{std::move(info), type, what, std::move(factory), std::move(erased)});
}

std::vector<std::string> Registry::add_from(const std::string& origin, const std::function<void(Registry&)>& add) {
  if (origin.empty()) throw std::logic_error("add_from: empty origin");
  adding_origin_ = origin;
  added_.clear();
  try {
    add(*this);
  } catch (...) {
    adding_origin_.clear();
    throw;
  }
  adding_origin_.clear();
  return std::move(added_);
}

void Registry::note_not_built(const std::vector<OptionalComponent>& table) {
  for (const auto& c : table) {
    const OptionalPart* part = nullptr;
    for (const auto& p : kOptionalParts)
      if (std::strcmp(p.name, c.part) == 0) part = &p;
    if (!part) throw std::logic_error(std::string("note_not_built: unknown part '") + c.part + "'");
    if (!part->built) not_built_[{c.kind, c.name}] = part->option;
  }
}

std::string Registry::not_built_option(const std::string& name, const std::string& kind) const {
  if (find(name, kind)) return "";
  auto it = not_built_.find({kind, name});
  return it == not_built_.end() ? "" : it->second;
}

std::string Registry::wrong_interface(const Entry& e, const char* wanted) {
  auto a = [](const char* w) { return std::string(std::strchr("aeiou", w[0]) ? "an " : "a ") + w; };
  return e.info.name + " is " + a(e.what) + ", not " + a(wanted);
}

std::shared_ptr<const void> Registry::build(const ComponentRef& ref, const std::string& kind) const {
  return entry(ref.name, kind).erased(ref.params, *this);
}

const char* Registry::interface_of(const std::string& name, const std::string& kind) const {
  auto it = entries_.find({kind, name});
  return it == entries_.end() ? nullptr : it->second.what;
}

const Registry::Entry& Registry::entry(const std::string& name, const std::string& kind) const {
  auto it = entries_.find({kind, name});
  if (it == entries_.end()) throw std::logic_error("no registered " + kind + " named '" + name + "'");
  return it->second;
}

const ComponentInfo* Registry::find(const std::string& name, const std::string& kind) const {
  auto it = entries_.find({kind, name});
  return it == entries_.end() ? nullptr : &it->second.info;
}

std::vector<std::string> Registry::kinds_of(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& [k, e] : entries_)
    if (k.second == name) out.push_back(k.first);
  return out;
}

std::vector<const ComponentInfo*> Registry::list(const std::string& kind) const {
  std::vector<const ComponentInfo*> out;
  for (const auto& [n, e] : entries_)
    if (kind.empty() || e.info.kind == kind) out.push_back(&e.info);
  return out;
}

std::vector<std::string> Registry::names(const std::string& kind) const {
  std::vector<std::string> out;
  for (const auto* i : list(kind)) out.push_back(i->name);
  return out;
}

ComponentRef Registry::resolve(const json& j, const std::string& kind, const std::string& path) const {
  std::string name, alias;
  json params = json::object();
  std::string params_path = path + ".params";
  if (j.is_string()) {
    name = j.get<std::string>();
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "name" && it.key() != "params" && it.key() != "as")
        throw InputError(path + "." + it.key(),
                         "unknown key '" + it.key() + "' (a component takes \"name\", \"params\" and \"as\")");
    if (j.contains("as")) {
      const json& a = j["as"];
      // One string (get<std::string>() returns a copy: begin() and end() of two copies never meet).
      const std::string text = a.is_string() ? a.get<std::string>() : std::string();
      if (text.empty() ||
          std::any_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
        throw InputError(path + ".as", "expected a non-empty one-line display name, got " + a.dump());
      alias = text;
    }
    if (!j.contains("name")) throw InputError(path, "missing \"name\"");
    if (!j["name"].is_string()) throw InputError(path + ".name", "expected a string, got " + j["name"].dump());
    name = j["name"].get<std::string>();
    if (j.contains("params")) params = j["params"];
  } else {
    throw InputError(path, "expected a " + kind + " name or {\"name\": ..., \"params\": {...}}, got " + j.dump());
  }
  const std::string name_path = j.is_object() ? path + ".name" : path;
  const ComponentInfo* info = find(name, kind);
  if (!info) {
    const std::string option = not_built_option(name, kind);
    if (!option.empty()) throw InputError(name_path, "'" + name + "' needs featbench built with " + option + "=ON");
    std::string msg = "unknown " + kind + " '" + name + "'";
    const auto other = kinds_of(name);
    if (!other.empty()) msg += " ('" + name + "' is a " + other.front() + ")";
    auto near = closest_names(name, names(kind));
    if (!near.empty()) {
      msg += " (closest: ";
      for (size_t i = 0; i < near.size(); ++i) msg += (i ? ", " : "") + near[i];
      msg += ")";
    } else {
      msg += "; registered: ";
      auto all = names(kind);
      for (size_t i = 0; i < all.size(); ++i) msg += (i ? ", " : "") + all[i];
    }
    throw InputError(name_path, msg);
  }
  ComponentRef ref{name, info->params.resolve(params, params_path), alias};
  if (info->check) info->check(ref.params, params_path);
  return ref;
}

}  // namespace fb
