// A contact model: one law of each kind (normal, damping, tangential) from
// the registry, with the chosen laws' settings. Read from a config's
// `contact` object: contact.normal, contact.damping and contact.tangential
// name the laws (defaults: the first of each list, the paper's model), and
// contact.<law name> holds a law's own settings. The fast kernel and the
// reference pipeline get the laws as types through visit(): no virtual call
// per contact.
#pragma once
#include <cstddef>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "quicksand/contact/registry.hpp"

namespace qs {

class JsonReader;

// A law as a value: f(LawTag<Hertz>{}) passes the type.
template <class Law>
struct LawTag {
  using type = Law;
};

namespace contact_detail {
template <class Law>
struct Slot {
  typename Law::Settings value{};
};
template <class... Lists>
struct AllSlots;
template <class... N, class... D, class... T>
struct AllSlots<LawList<N...>, LawList<D...>, LawList<T...>> {
  using type = std::tuple<Slot<N>..., Slot<D>..., Slot<T>...>;
};
// f(LawTag<Law>{}) for the index-th law of the list.
template <class F, class... Laws>
void visit_index(std::size_t index, LawList<Laws...>, F&& f) {
  std::size_t k = 0;
  (void)((k++ == index ? (f(LawTag<Laws>{}), true) : false) || ...);
}
template <class... Laws>
std::vector<const char*> names_of(LawList<Laws...>) {
  return {Laws::name...};
}
}  // namespace contact_detail

class ContactModel {
 public:
  // Throws Error naming the key: an unknown law, a law's bad setting, or
  // settings given for a law the config does not choose.
  static ContactModel read(JsonReader& contact);
  // The model with another tangential law, settings as given (tests, bench).
  static ContactModel with_tangential(const std::string& name);

  // f(LawTag<Normal>{}, LawTag<Damping>{}, LawTag<Tangential>{}).
  template <class F>
  void visit(F&& f) const {
    contact_detail::visit_index(normal_, NormalLaws{}, [&](auto n) {
      contact_detail::visit_index(damping_, DampingLaws{}, [&](auto d) {
        contact_detail::visit_index(tangential_, TangentialLaws{}, [&](auto t) { f(n, d, t); });
      });
    });
  }
  template <class Law>
  const typename Law::Settings& settings() const {
    return std::get<contact_detail::Slot<Law>>(settings_).value;
  }
  template <class Law>
  typename Law::Settings& settings() {
    return std::get<contact_detail::Slot<Law>>(settings_).value;
  }

  const char* normal_name() const;
  const char* damping_name() const;
  const char* tangential_name() const;
  // "hertz + critical_fraction + mindlin_deresiewicz"
  std::string describe() const;
  bool operator==(const ContactModel& o) const {
    return normal_ == o.normal_ && damping_ == o.damping_ && tangential_ == o.tangential_;
  }
  bool operator!=(const ContactModel& o) const { return !(*this == o); }

  // Every registered law's name, by kind (for `dem models` and messages).
  static std::vector<const char*> normal_names() { return contact_detail::names_of(NormalLaws{}); }
  static std::vector<const char*> tangential_names() { return contact_detail::names_of(TangentialLaws{}); }

 private:
  std::size_t normal_ = 0, damping_ = 0, tangential_ = 0;
  typename contact_detail::AllSlots<NormalLaws, DampingLaws, TangentialLaws>::type settings_;
};

}  // namespace qs
