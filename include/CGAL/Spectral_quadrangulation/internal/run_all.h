// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Independent tasks f(0) … f(n − 1), at once with TBB when it is linked and more than one thread
// may run, else one after the other: each task writes only its own slot, so the results are the
// same whatever the thread count.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_RUN_ALL_H
#define CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_RUN_ALL_H

#include <cstddef>

#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

// Whether more than one thread may run at once (layout trials, searches).
inline bool parallel_trials()
{
#ifdef CGAL_LINKED_WITH_TBB
  return tbb::this_task_arena::max_concurrency() > 1;
#else
  return false;
#endif
}

// f(0) … f(n − 1), at once with TBB; each writes only its own slot.
template <class F>
void run_all(std::size_t n, const F& f)
{
#ifdef CGAL_LINKED_WITH_TBB
  if(n > 1 && parallel_trials())
  {
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) { f(k); });
    return;
  }
#endif
  for(std::size_t k = 0; k < n; ++k) f(k);
}

} // namespace internal
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
