// What every contact law (a normal, damping or tangential sub-model of the
// contact pipeline) declares, so that the registry (contact/registry.hpp)
// can parse, name, store and dispatch it without knowing it:
//
//   static constexpr const char* name;          its config name
//   static constexpr const char* description;   one line, with its source
//   struct Settings;                            its own config keys, under contact.<name>
//   static Settings read(JsonReader& keys);     reads (and range-checks) them
//   struct Params;                              what the force loop uses, derived once
//   static Params params(const Material&, const Settings&);
//
// and per kind the functions of the pipeline stage it fills (see the kinds'
// headers: normal/hertz.hpp, damping/critical_fraction.hpp,
// tangential/mindlin_noslip.hpp). A tangential law also lists the per-contact
// history it keeps beyond the pipeline's own (HistoryField below): those
// fields are what its samples and checkpoints store.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "quicksand/contact/contact_state.hpp"

namespace qs {

class JsonReader;

// A field of ContactState a law keeps, and its dataset under /contacts.
struct HistoryField {
  enum class Kind { vector, scalar, small_int };
  const char* name;
  Kind kind;
  std::size_t offset;  // in ContactState
  const char* units;   // the dataset's units attribute ("N", "1", ...)
};

// A law without settings of its own (it takes its parameters from the material).
struct NoSettings {};

}  // namespace qs
