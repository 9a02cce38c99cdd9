// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The two exceptions of the package. Every stage throws one of them, never a bare CGAL
// assertion, so that an application can tell bad input (its fault) from a method failure.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_EXCEPTIONS_H
#define CGAL_SPECTRAL_QUADRANGULATION_EXCEPTIONS_H

#include <stdexcept>
#include <string>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Thrown for a mesh or a parameter the method cannot accept; the message says what and where
/// (one offending element). Nothing the caller owns has been modified when it is thrown.
class Invalid_input : public std::invalid_argument
{
public:
  explicit Invalid_input(const std::string& what) : std::invalid_argument(what) {}
};

/// Thrown when a stage cannot produce a valid result on valid input (a solver that does not
/// converge, a factorization that breaks down on every fallback, ...).
class Quadrangulation_failure : public std::runtime_error
{
public:
  explicit Quadrangulation_failure(const std::string& what) : std::runtime_error(what) {}
};

/// Thrown when the visitor asked to stop (see Default_visitor.h); nothing the caller owns has
/// been modified.
class Quadrangulation_cancelled : public std::runtime_error
{
public:
  explicit Quadrangulation_cancelled(const std::string& what) : std::runtime_error(what) {}
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
