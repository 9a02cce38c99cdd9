// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Progress and cancellation hooks of `CGAL::spectral_quadrangulate` (the `visitor` named
// parameter). A visitor is told when each stage starts and ends, in order, once per connected
// component, and is asked before and after each stage whether to stop: the run then throws
// `Quadrangulation_cancelled`, and nothing the caller owns has been changed.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_DEFAULT_VISITOR_H
#define CGAL_SPECTRAL_QUADRANGULATION_DEFAULT_VISITOR_H

namespace CGAL {
namespace Spectral_quadrangulation {

/// The stages of a run, in the order they are visited (the direction field and the constrained
/// eigenproblem only when orientation, alignment or node constraints are asked).
enum class Quadrangulation_stage
{
  operators,                  ///< input checks, cotangent and mass matrices, Taylor operators, features
  direction_field,            ///< the automatic cross field
  eigenfunction_selection,    ///< the band of eigenfunctions, their complexes and atlases, the choice
  constrained_eigenproblem,   ///< orientation, alignment and node constraints
  parameterization,           ///< the seamless map over the atlas
  extraction                  ///< the grid of every patch, relaxation, the output mesh
};

/// A name for messages.
inline const char* stage_name(Quadrangulation_stage s)
{
  switch(s)
  {
    case Quadrangulation_stage::operators: return "operators";
    case Quadrangulation_stage::direction_field: return "direction field";
    case Quadrangulation_stage::eigenfunction_selection: return "eigenfunction selection";
    case Quadrangulation_stage::constrained_eigenproblem: return "constrained eigenproblem";
    case Quadrangulation_stage::parameterization: return "parameterization";
    default: return "extraction";
  }
}

/// The visitor used when none is given: does nothing, never stops. A user visitor has the same
/// three members (pass `std::ref(v)` to keep its state).
struct Default_visitor
{
  /// Called when stage `s` starts.
  void stage_started(Quadrangulation_stage) {}
  /// Called when stage `s` ends, with its seconds.
  void stage_finished(Quadrangulation_stage, double) {}
  /// Asked before and after every stage: true stops the run (`Quadrangulation_cancelled`).
  bool should_stop() { return false; }
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
