// What each method of the vocabulary (methods/method.h) gives for one receiver epoch the
// collaborative solver solved: the one place that picks a method's position out of a
// ReceiverEpochResult, for `canyon run`'s files and the live server's messages alike.
#pragma once

#include "canyon/collab/collaborative.h"
#include "canyon/methods/method.h"

namespace canyon::collab {

// The fix of `method` in `result`:
//   ls          result.ls
//   wls-fde     result.aided.initial
//   sdm-ne-wls  result.aided.solution; excluded: its FDE's, then result.aided.excluded_nlos
//   fgo         result.fgo(), sdm-fgo result.sdm_fgo(): the factor graph's solutions; no
//               position for a receiver without a factor graph (an empty solution's status)
//   sdm, cp-dd2cc, cp-3dma
//               their position (sdm_pos_ecef; cp_*.pos_ecef unless kNoFix) with the wls-fde
//               solution's status, covariance and satellites and the epoch's time tag (status
//               kConverged when wls-fde had no position); cp-*: collab_status and the helpers
//               whose baselines were used (none for a correction the guard rejected, whose
//               position is the receiver's own answer).
methods::MethodFix FixOf(const ReceiverEpochResult& result, methods::Method method);

// Every method's fix, in the table's order, with the predicted class and error.
methods::ReceiverFixes FixesOf(const ReceiverEpochResult& result);

}  // namespace canyon::collab
