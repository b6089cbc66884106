#!/usr/bin/env bash
# Builds the C++ core, the command line and the tests with AddressSanitizer
# and UndefinedBehaviorSanitizer in build-asan/ (scripts/sanitized_build.sh),
# and runs the C++ tests there. Any sanitizer report fails the test it happens
# in. Needs scripts/setup.sh first.
#   scripts/sanitize.sh         every test but the sweeps and repeats (below)
#   scripts/sanitize.sh --all   those too
# The sweeps run many pushes through the code single pushes run, each many
# times slower under the sanitizers (15 to 30 times at -O1) than without;
# scripts/test.sh runs them, and the tests that repeat, on another
# robot or with another push, code a sanitized test already runs: the 10 s
# standing of each Menagerie robot (the loaders' code runs sanitized in
# Menagerie.* and Cli.CheckFindsTheMenagerieRobots, standing before every
# push), the own time scale's pushes (the scaling runs for every robot), and
# of each robot's end-to-end tests all but one (every one of them runs the
# robot's own gains; Playground's G1, H1 and Berkeley run the code Menagerie's do), and
# humanoid56's pushes that another sanitized push repeats: 10 s of quiet
# standing (standing comes before every push), four of the six postural
# pushes (one forward and one sideways stay), two of the three forward steps
# (Stepping.RescuesAForwardPushThatPosturalBalanceCannot stays), the
# diagonal's several steps (Stepping.AfterAStepTheTrailingFootStepsNext
# takes several), the step backward (the thrown boxes' is one), two of the
# four crossovers (humanoid56's sideways one and the G1's stay), the push
# without collision avoidance, the two postural pushes with other priorities
# and upright terms, the scenario's gains over the robot's own (the command
# line's --set test runs that code), the determinism test's second run, the
# Fig. 12 footprints (the other figures' code runs) and the bench command
# under a push (speed is measured without sanitizers).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/sanitized_build.sh
configure_sanitized_build
cmake --build build-asan -j "$JOBS"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
SWEEPS='^(Tune\.FindsTheH1sDeeperLanding|Envelope\.WorkersDoNotChangeTheResults|Stepping\.(TheForwardDiagonalsHoldAHundredNewtons|AReducedEnvelopeIsRecoveredAllRound|WithTheCapturePointAsItsTargetItStepsThereAndRecoversAllRound))'
REPEATS='^(Menagerie/(MenagerieStanding|OwnTimeScale)\.|Stepping\.(ApptronikApollo(StepsForwardWithItsOwnGains|LandsAtOnceWithItsLandingDepth)|UnitreeG1(RecoversAForwardPushThatPosturalBalanceCannot|sCrossoverLandsWithinItsReach|WithHandsRecoversAForwardPushThatPosturalBalanceCannot)|UnitreeH1sArmsComeBackAfterABackwardStep|BoosterT1RecoversAForwardPushWithTheH1sDeeperLanding|PlaygroundG1AndH1RecoverForwardPushesThatPosturalBalanceCannot|PlaygroundBerkeleyRecoversAForwardPushFromAPoseOfItsFeetAlone|ForwardPushesOfThePaperRecoveredTheStrongerWithALongerFirstStep|StrongerPushLongerStepLandingNearTheTargetThatFollowedThePush|DiagonalPushSeveralStepsThenStandingStill|BackwardPushStepsBackward|AForwardDiagonalCrossoverPassesBehindTheSupportHeel|ARearCrossoverGoesOnRoundTheHeelWithoutTurningBack|DiagonalPushWithoutAvoidanceStrikesTheSupportLeg)|PosturalBalance\.(ABentTrunkStraightensUpOnlyWithTheUprightAngularMomentum|LinearPriorityYieldsTheTrunkAngularKeepsItUpright)|Simulation\.AScenariosGainsRunAsAGainsFileWithThemAndOverTheRobotsOwn|Determinism\.SameInputsSameResults|Figures\.Fig12FootprintsAreWhereTheStepsLanded|Cli\.BenchTimesStatesOfAStepUnderAPushScaledToTheRobot|QuietStanding\.TenSecondsWithoutDrift|Postural/PushInPlace\.SurvivedWithSteppingOff/(F40N_heading0|F40N_heading180|F30N_heading270|F60N_heading90)$)'
exclude=(-E "$SWEEPS|$REPEATS")
[ "${1:-}" = --all ] && exclude=()
cd build-asan
ctest --output-on-failure -j "$JOBS" "${exclude[@]}"
