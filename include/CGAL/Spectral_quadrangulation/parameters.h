// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Named parameters of the package. CGAL 5.5's parameter list is closed, so the package defines
// its tags beside CGAL's in `CGAL::internal_np` and a pack type deriving from
// `CGAL::Named_function_parameters` that adds members for its own tags and for the CGAL tags it
// documents. Users write
//   namespace SQP = CGAL::Spectral_quadrangulation::parameters;
//   SQP::sizing_map(sm).vertex_point_map(vpm).eigen_solver_traits(traits)
// and `SQP::combine(cgal_pack, sqp_pack, ...)` joins packs built separately.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_PARAMETERS_H
#define CGAL_SPECTRAL_QUADRANGULATION_PARAMETERS_H

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

namespace CGAL {
namespace internal_np {
// A future CGAL tag with the same name gives a redefinition error at once, never a silent clash.
#define CGAL_SQ_NP(X, Y, Z) enum X { Y };
#include <CGAL/Spectral_quadrangulation/internal/parameters_list.h>
#undef CGAL_SQ_NP
} // namespace internal_np

namespace Spectral_quadrangulation {

/// A named-parameter pack: IS-A CGAL pack, so every CGAL function and helper accepts it.
template <typename T, typename Tag, typename Base = CGAL::internal_np::No_property>
struct Named_parameters : CGAL::Named_function_parameters<T, Tag, Base>
{
  typedef CGAL::Named_function_parameters<T, Tag, Base> Cgal_np;
  using Cgal_np::Cgal_np;
  Named_parameters() = default;
  explicit Named_parameters(const Cgal_np& np) : Cgal_np(np) {}

  // Links are stored as the CGAL base type, so CGAL's lookups (which walk `base`) work unchanged.
#define CGAL_SQ_NP(X, Y, Z)                                                                     \
  template <typename K>                                                                         \
  Named_parameters<K, CGAL::internal_np::X, Cgal_np> Z(const K& k) const                        \
  { return Named_parameters<K, CGAL::internal_np::X, Cgal_np>(k, *this); }
#include <CGAL/Spectral_quadrangulation/internal/parameters_list.h>
#include <CGAL/Spectral_quadrangulation/internal/cgal_parameters_list.h>
#undef CGAL_SQ_NP
};

namespace parameters {
// Inside CGAL::Spectral_quadrangulation, `parameters::` names this namespace and hides
// CGAL::parameters: re-export what implementation and user code read packs with.
using CGAL::parameters::get_parameter;
using CGAL::parameters::get_parameter_reference;
using CGAL::parameters::choose_parameter;
using CGAL::parameters::is_default_parameter;
using CGAL::parameters::default_values;
using CGAL::parameters::Default_named_parameters;

#define CGAL_SQ_NP(X, Y, Z)                                                                     \
  template <typename K>                                                                         \
  Named_parameters<K, CGAL::internal_np::X> Z(const K& k)                                       \
  { return Named_parameters<K, CGAL::internal_np::X>(k); }
#include <CGAL/Spectral_quadrangulation/internal/parameters_list.h>
#include <CGAL/Spectral_quadrangulation/internal/cgal_parameters_list.h>
#undef CGAL_SQ_NP

namespace internal {
// Re-stacks every link of `s` on top of `d`.
template <class Dst, class T, class Tag>
CGAL::Named_function_parameters<T, Tag, Dst>
rebase(const CGAL::Named_function_parameters<T, Tag, CGAL::internal_np::No_property>& s, const Dst& d)
{ return CGAL::Named_function_parameters<T, Tag, Dst>(s.v, d); }

template <class Dst, class T, class Tag, class Base>
auto rebase(const CGAL::Named_function_parameters<T, Tag, Base>& s, const Dst& d)
{
  auto inner = rebase(static_cast<const Base&>(s), d);
  return CGAL::Named_function_parameters<T, Tag, decltype(inner)>(s.v, inner);
}
} // namespace internal

/// Lifts a CGAL pack into the package's pack type (so that package members can be chained).
template <class T, class Tag, class Base>
Named_parameters<T, Tag, Base> combine(const CGAL::Named_function_parameters<T, Tag, Base>& np)
{ return Named_parameters<T, Tag, Base>(np); }

/// Joins several packs (CGAL's or the package's) into one; later packs sit on top.
template <class T, class Tag, class Base, class T2, class Tag2, class Base2, class... NPs>
auto combine(const CGAL::Named_function_parameters<T, Tag, Base>& np,
             const CGAL::Named_function_parameters<T2, Tag2, Base2>& np2, const NPs&... nps)
{ return combine(internal::rebase(np2, np), nps...); }

} // namespace parameters
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif // CGAL_SPECTRAL_QUADRANGULATION_PARAMETERS_H
