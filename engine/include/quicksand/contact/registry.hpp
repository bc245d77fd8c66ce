// The contact laws a config can name, by kind: a new law is its own header
// (its interface: contact/law.hpp) and one entry in a list here. The
// config's parser, the names in its error messages, `dem models`, the fast
// kernel's instantiations and the sample files' history datasets all come
// from these lists.
#pragma once
#include <cstddef>

#include "quicksand/contact/damping/critical_fraction.hpp"
#include "quicksand/contact/normal/hertz.hpp"
#include "quicksand/contact/normal/linear.hpp"
#include "quicksand/contact/tangential/cundall_strack.hpp"
#include "quicksand/contact/tangential/mindlin_deresiewicz.hpp"
#include "quicksand/contact/tangential/mindlin_noslip.hpp"

namespace qs {

template <class... Laws>
struct LawList {
  static constexpr std::size_t size = sizeof...(Laws);
};

// The first law of each list is the default (the paper's model).
using NormalLaws = LawList<Hertz, LinearNormal>;
using DampingLaws = LawList<CriticalFraction>;
using TangentialLaws = LawList<MindlinDeresiewicz, MindlinNoSlip, CundallStrack>;

}  // namespace qs
