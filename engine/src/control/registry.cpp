#include "quicksand/control/registry.hpp"

#include <type_traits>
#include <utility>

#include "quicksand/io/json_reader.hpp"

namespace qs {

namespace {

// f(LoadingTag<C>{}, index as a constant) for every registered loading.
template <class C>
struct LoadingTag {
  using type = C;
};
template <class F, class... Cs, std::size_t... I>
void for_each_loading(LoadingList<Cs...>, std::index_sequence<I...>, F&& f) {
  (f(LoadingTag<Cs>{}, std::integral_constant<std::size_t, I>{}), ...);
}
template <class F, class... Cs>
void for_each_loading(LoadingList<Cs...> list, F&& f) {
  for_each_loading(list, std::index_sequence_for<Cs...>{}, std::forward<F>(f));
}

// A control constructed from (settings, start), whichever constructor it has.
template <class C>
std::unique_ptr<Control> construct(const typename C::Settings& s, const LoadingStart& start) {
  if constexpr (std::is_constructible_v<C, const typename C::Settings&, const LoadingStart&>)
    return std::make_unique<C>(s, start);
  else
    return std::make_unique<C>(s, start.state);
}

// An optional trait of a loading's Settings: get(settings) where its
// Settings have it (get's return type names the member, so that a Settings
// without it drops out), else `otherwise`.
template <class R, class Settings, class Get>
R trait(const Settings& settings, Get get, R otherwise) {
  return std::visit(
      [&](const auto& s) -> R {
        if constexpr (std::is_invocable_v<Get, decltype(s)>)
          return get(s);
        else
          return otherwise;
      },
      settings);
}

}  // namespace

LoadingSpec::LoadingSpec() : settings_(std::in_place_index<0>) {}

LoadingSpec LoadingSpec::read(JsonReader& control) {
  LoadingSpec spec;
  const std::string type = control.string("type", StrainRateControl::name);  // (the list's first)
  bool found = false;
  std::string names;
  for_each_loading(Loadings{}, [&](auto tag, auto k) {
    using C = typename decltype(tag)::type;
    names += std::string(names.empty() ? "" : ", ") + C::name;
    if (type != C::name) return;
    spec.index_ = k;
    spec.settings_.template emplace<decltype(k)::value>(C::read(control));
    found = true;
  });
  if (!found) control.fail("type", "must be one of " + names + " (got \"" + type + "\")");
  return spec;
}

std::unique_ptr<Control> LoadingSpec::make(const LoadingStart& start) const {
  std::unique_ptr<Control> out;
  for_each_loading(Loadings{}, [&](auto tag, auto k) {
    using C = typename decltype(tag)::type;
    if (k == index_) out = construct<C>(std::get<decltype(k)::value>(settings_), start);
  });
  return out;
}

bool LoadingSpec::ends_by_itself() const {
  return trait(settings_, [](const auto& s) -> decltype(s.ends_by_itself()) { return s.ends_by_itself(); }, false);
}

bool LoadingSpec::reverses_strain() const {
  return trait(settings_, [](const auto& s) -> decltype(s.reverses_strain()) { return s.reverses_strain(); },
               false);
}

std::optional<double> LoadingSpec::eps_dev_rate() const {
  return trait(settings_, [](const auto& s) -> decltype(s.eps_dev_rate()) { return s.eps_dev_rate(); },
               std::optional<double>{});
}

std::optional<double> LoadingSpec::expected_duration() const {
  return trait(
      settings_, [](const auto& s) -> decltype(s.expected_duration()) { return s.expected_duration(); },
      std::optional<double>{});
}

const char* LoadingSpec::type() const {
  const char* out = "";
  for_each_loading(Loadings{}, [&](auto tag, auto k) {
    if (k == index_) out = decltype(tag)::type::name;
  });
  return out;
}

std::vector<LoadingSpec::Registered> LoadingSpec::registered() {
  std::vector<Registered> out;
  for_each_loading(Loadings{}, [&](auto tag, auto) {
    using C = typename decltype(tag)::type;
    out.push_back({C::name, C::description, C::rate_keys});
  });
  return out;
}

}  // namespace qs
