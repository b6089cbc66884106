// The higher-level controller: the phase machine as a table.
#include <gtest/gtest.h>

#include "mstep/controller.h"

namespace mstep {
namespace {

struct Row {
  Phase from;
  PhaseSignals signals;
  Phase to;
  const char* why;
};

PhaseSignals Sig(std::initializer_list<bool PhaseSignals::*> set,
                 std::initializer_list<bool PhaseSignals::*> unset = {}) {
  PhaseSignals s;
  for (auto m : set) s.*m = true;
  for (auto m : unset) s.*m = false;
  return s;
}

TEST(PhaseMachine, TransitionTable) {
  using S = PhaseSignals;
  const Row rows[] = {
      {Phase::kBalance, Sig({}), Phase::kBalance, "quiet"},
      {Phase::kBalance, Sig({&S::trigger_outside}), Phase::kPreparatory, "trigger leaves polygon"},
      {Phase::kBalance, Sig({&S::trigger_outside}, {&S::stepping_enabled}), Phase::kBalance,
       "stepping switched off"},
      {Phase::kBalance, Sig({&S::trigger_outside}, {&S::settled}), Phase::kBalance,
       "just landed: settle first"},
      {Phase::kPreparatory, Sig({&S::trigger_outside}), Phase::kPreparatory, "waiting for lift"},
      {Phase::kPreparatory, Sig({&S::lift_outside}), Phase::kLifting, "lift indicator out"},
      {Phase::kPreparatory, Sig({&S::recovered}), Phase::kBalance, "push absorbed"},
      {Phase::kPreparatory, Sig({&S::lift_outside, &S::recovered}), Phase::kLifting,
       "lift wins over recovery"},
      {Phase::kLifting, Sig({}), Phase::kLifting, "foot on its way"},
      {Phase::kLifting, Sig({&S::near_target}), Phase::kLanding, "within 2 cm of s_proj"},
      {Phase::kLifting, Sig({&S::touchdown}), Phase::kBalance, "early touchdown"},
      {Phase::kLanding, Sig({&S::near_target}), Phase::kLanding, "landing until contact"},
      {Phase::kLanding, Sig({&S::touchdown}), Phase::kBalance, "touchdown: decide again"},
      {Phase::kLanding, Sig({&S::touchdown}, {&S::stepping_enabled}), Phase::kBalance,
       "touchdown with stepping off"},
  };
  for (const Row& r : rows)
    EXPECT_EQ(NextPhase(r.from, r.signals), r.to)
        << PhaseName(r.from) << ": " << r.why << " -> " << PhaseName(NextPhase(r.from, r.signals));
}

TEST(PhaseMachine, EveryPhaseHasAName) {
  for (int p = 0; p < static_cast<int>(Phase::kCount); ++p)
    EXPECT_STRNE(PhaseName(static_cast<Phase>(p)), "?");
}

}  // namespace
}  // namespace mstep
