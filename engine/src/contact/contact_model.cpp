#include "quicksand/contact/contact_model.hpp"

#include "quicksand/io/json_reader.hpp"

namespace qs {

namespace {

std::string joined(const std::vector<const char*>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k) out += (k ? (k + 1 == names.size() ? " or \"" : ", \"") : "\"") +
                                                        std::string(names[k]) + "\"";
  return out;
}

// The index of `name` in the list, or an error naming the key and the choices.
template <class List>
std::size_t index_of(const std::string& name, JsonReader& contact, const char* key, List list) {
  const std::vector<const char*> names = contact_detail::names_of(list);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (name == names[k]) return k;
  contact.fail(key, "must be " + joined(names) + " (got \"" + name + "\")");
}

template <class List>
const char* name_at(std::size_t index, List list) {
  return contact_detail::names_of(list)[index];
}

}  // namespace

ContactModel ContactModel::read(JsonReader& contact) {
  ContactModel m;
  m.normal_ = index_of(contact.string("normal", m.normal_name()), contact, "normal", NormalLaws{});
  m.damping_ = index_of(contact.string("damping", m.damping_name()), contact, "damping", DampingLaws{});
  m.tangential_ = index_of(contact.string("tangential", m.tangential_name()), contact, "tangential", TangentialLaws{});
  // The chosen laws read their own settings; another law's are a mistake.
  const auto each = [&](auto list, std::size_t chosen, const char* kind) {
    for (std::size_t k = 0; k < decltype(list)::size; ++k)
      contact_detail::visit_index(k, list, [&](auto tag) {
        using Law = typename decltype(tag)::type;
        if (k == chosen) {
          JsonReader keys = contact.object(Law::name);
          m.settings<Law>() = Law::read(keys);
          keys.finish();
        } else if (contact.has(Law::name)) {
          contact.fail(Law::name, std::string("holds the settings of a law the config does not choose (contact.") +
                                      kind + " is \"" + name_at(chosen, list) + "\")");
        }
      });
  };
  each(NormalLaws{}, m.normal_, "normal");
  each(DampingLaws{}, m.damping_, "damping");
  each(TangentialLaws{}, m.tangential_, "tangential");
  return m;
}

ContactModel ContactModel::with_tangential(const std::string& name) {
  const nlohmann::json j = {{"tangential", name}};
  JsonReader r(j, "contact");
  ContactModel m = read(r);
  r.finish();
  return m;
}

const char* ContactModel::normal_name() const { return name_at(normal_, NormalLaws{}); }
const char* ContactModel::damping_name() const { return name_at(damping_, DampingLaws{}); }
const char* ContactModel::tangential_name() const { return name_at(tangential_, TangentialLaws{}); }

std::string ContactModel::describe() const {
  return std::string(normal_name()) + " + " + damping_name() + " + " + tangential_name();
}

}  // namespace qs
