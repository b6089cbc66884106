# Controller gains and thresholds. Values the paper gives are marked "paper";
# the others it leaves open and were chosen by experiment on the 56 kg robot
# (models/humanoid56.xml); the reason stands beside each. Those marked
# "searched" were then refined together by a local search that maximised the
# 0.5 s pushes recovered in eight directions (README: "How the defaults were
# chosen"); the earlier hand-chosen value is given.
#
# Lengths are given in the robot's own units, which mstep reads off the robot
# (`mstep check ROBOT.yaml` prints them): the stance width (between the soles'
# centres, standing), the leg length (hip joint to sole, straight) and the
# sole length. The same file then fits a robot of another size. Each such
# value says what it is for humanoid56 (stance 0.18 m, leg 0.804 m, sole 0.22 m),
# rounded from the metres it was searched in.
#
# Times (s), rates (1/s) and stiffnesses (1/s²) are given for a robot whose CoM
# stands reference_com_height high (humanoid56: 0.870 m). A robot whose CoM
# stands at z falls as an inverted pendulum of time constant √(z/g), so mstep
# gives it each time × t, each rate ÷ t and each stiffness ÷ t², with
# t = √(z / reference_com_height) rounded to a thousandth (`mstep check` prints
# it; 0.8 for a CoM at 0.56 m). Accelerations, weights and friction_velocity
# are kept.

reference_com_height: 0.87   # m (0: every time and gain used as given, whatever the robot); humanoid56's standing CoM height, 0.8698 m, to the 0.1 % the time scale is rounded to, so its gains are used exactly as searched. Measured (README, "Bring your own humanoid"): the T1 forward 70 N against 60 N, the Berkeley Humanoid 35 N against 25 N, the G1 176 of its 264 sweep pushes against 160; the H1 and the Apollo, near humanoid56 in size, lose a few (180 / 203 against 185 / 208)

momentum:                    # Sec. II, eq. (1)-(2)
  gamma_lp: [40, 40, 40]     # Γ_lp (1/s²): CoM stiffness; ~1 Hz, as in Lee & Goswami's examples
  gamma_ld: [12, 12, 12]     # Γ_ld (1/s): ≈ 2√Γ_lp, critically damped CoM
  gamma_kd: [8, 8, 8]        # Γ_kd (1/s): angular momentum damping
  upright_rate: 2            # 1/s (chosen, not searched: a trunk bent 0.4 rad at the waist is upright in about 1.5 s): k_d, in postural balance and while stepping, is the angular momentum of the upper body turning back to its default pose at this rate (0: eq. 2 with the paper's k_d = 0, with which a bent trunk stays bent; while stepping the paper also says k̇_d = 0, and mstep keeps eq. 2: README, "Where mstep departs")

contact:                     # stage 1: admissible contact forces
  friction: 0.8              # μ of the friction pyramid, below the soles' 1.0 for margin
  priority_weight: 1000      # weight of the prioritised momentum over the other (≈ strict)
  regularization: 1.0e-2     # ε on the corner forces (weight of the lower-priority rows is 1)
  sole_margin: 0.01          # m: planned CoPs stay this far inside the sole edges; a CoP on the very edge tips the foot in MuJoCo's soft contact
  ankle_cop_limit: false     # true: a support sole's planned CoP stays where its ankle's motors hold it under the sole's share of the weight (torque limit / weight from the ankle's axes), within the sole (tasks.torque_limits plans so too)

tasks:                       # stage 2: secondary objectives (weights relative to momentum)
  momentum_weight: 1.0        # the momentum rate's weight when it is an objective (momentum_constraint false); with the constraint it is met exactly and this does not matter
  momentum_constraint: true  # stage 2 meets stage 1's admissible momentum rate exactly (A q̈ = ḣ_a), so stage 3's torques agree with the contact forces planned. false: the rate is an objective of weight momentum_weight (the design's weighted least squares) and only the feet are held exactly. A robot's own gain: the Unitree H1's legs (five joints, pitch-only ankles) cannot move its CoM sideways or roll it with the feet flat, so an exact rate is asked of its arms, which swing at their 40 N m limits and up to 2.9 rad for seconds after a step. Its description sets false with momentum_weight 300: 185 of its 336 sweep pushes recovered against 166 (30: 189, 100: 181), backward 60 N against 50 N. On humanoid56 (false, 300) the tuning set gives 119 of 130, as with the constraint, but 45° falls to 90 N against 150 N
  upper_body_weight: 2.5     # default upper-body pose (the paper: upper body holds its pose); searched (was 2.0)
  swing_foot_weight: 520       # swing foot to T_d; searched (524.9, rounded; was 420)
  posture_weight: 0.3        # pull of every joint to the default pose (null space); searched (was 0.05): a firmer posture keeps the legs from drifting between fast successive steps
  pelvis_weight: 12          # pelvis upright, heading free: keeps the trunk up under angular priority; searched (was 10)
  leg_twist_weight: 1        # the swing leg's twist about the vertical (hip and ankle) held at the default pose (0: off): the swivel is redundant with the swing-foot task, and left free it can drift to the joint limits in a fast swing and the foot spins; searched
  regularization: 1.0e-4
  upper_body_kp: 200
  upper_body_kd: 28
  posture_kp: 60
  posture_kd: 15
  pelvis_kp: 100
  pelvis_kd: 20
  leg_twist_kp: 100
  leg_twist_kd: 20
  swing_kp: 420              # swing foot: reaches s_proj in ~0.3 s without overshoot; a slower swing lets a stronger push carry the foot farther (Fig. 9); searched (422.4, rounded; was 400)
  swing_kd: 41               # = 2√kp, critically damped
  swing_rot_kp: 150
  swing_rot_kd: 25
  swing_max_acc: 88          # m/s²: a far target asks a bounded acceleration, not one that saturates every motor (0: unbounded); searched (88.38, rounded; was 67); forward it matters beyond the pushes searched: 0 recovers as many of them (120 / 107 of the tuning / held-out sets against 119 / 106; 650 of the 720 compass pushes against 647) but holds 160 N forward against 200 N, and 90 N at 45° against 100 N
  contact_kd: 20             # a_c = -K v_c, against MuJoCo's soft-contact slip
  torque_limits: false       # true: stage 2 plans within the motors' torque ranges, and stage 1 each support sole's CoP where its ankle holds it (as ankle_cop_limit: stage 2 cannot move a support ankle's torque); false: stage 3 clamps the torques it computes. Measured (README, "Switches beyond the paper"): true recovers 106 / 97 of the tuning / held-out pushes against 119 / 106, and 100 / 180 N forward / backward against 200 / 210 N
  joint_limit_time: 0        # s: stage 2 bounds each limited joint's acceleration so that, held, it stops inside its range within this time (0: off); measured: 0.02 s recovers 117 / 104, 0.05 s 110 / 96
  knee_limit_time: 0         # s: the same bound on the knees alone (joint_limit_time, if set, bounds them too)
  friction_velocity: 0        # rad/s (0: off): stage 3 adds each joint's MJCF frictionloss f as f·tanh(v / friction_velocity), v the joint's velocity a time step on under the planned q̈; MuJoCo's friction is a constraint force, outside qfrc_bias and qfrc_passive, so the inverse dynamics leaves it out. humanoid56 and the H1 have none. A robot's own gain: the Apollo's joints have up to 21 N m and its description sets 0.05, with which it recovers 196 of its 216 sweep pushes against 168 (0.01: 177, 0.2: 190); on the G1 (0.3 N m), the T1 (0.1 N m) and the Berkeley Humanoid (1 N m, on 5 N m ankle rolls) it lost pushes (139 / 140 / 78 against 160 / 145 / 105): there the friction holds weak joints the motors cannot, and compensating it with the measured velocity feeds their chatter
  toe_give: 0.02             # rad: the joints a foot body carries (toes) are held at the standing pose by a servo that turns 0.02 rad under the robot's weight at the toe's lever (the sole beyond its joint), or as stiff as the toe's inertia allows at the time step (mstep check warns where that is weaker); the plan carries the ground's force on the sole through the foot body alone. Not searched: no shipped robot has toes

balance_priority: linear     # postural balance: linear first (the trunk yields, hip strategy)
balance_priority_stepping: angular  # postural balance when stepping is available: the trunk stays upright (the hip strategy folds it by 0.3 rad or more before a step, and the step then fails); a push beyond the ankle strategy is taken by a step
stepping_priority: angular   # paper: angular first while stepping (trunk upright)

stepping:                    # Sec. III-IV
  trigger: {d_l: 4, d_k: 4}    # paper: desired CoP for the control trigger
  lift: {d_l: 2, d_k: 2}       # paper: desired CoP for the lifting time
  target: {d_l: 4, d_k: 25}    # paper: desired CoP for the target stepping point
  target_indicator: desired_cop  # paper: the target stepping point from the desired CoP above; capture_point: from the capture point r_G + ṙ_G/ω (Pratt et al., one of the other indicators the paper names; it has no gains). Measured (README, "Switches beyond the paper"): on humanoid56 686 of the 720 compass pushes against 647, but the Menagerie robots recover fewer (G1 153 / 264 against 176)
  swing_timing: reactive       # paper: trajectory-free, the swing foot driven toward s_proj and landing when near it. timed: capture-point stepping's swing for comparison (README, "Capture-point stepping"): lift-off to touchdown in step_time on a planned time (across, guided to rest over s_des by 80 % of it; up, swing_height at mid-swing; no detour round the support foot), to the capture point predicted at the planned touchdown when target_indicator is capture_point
  step_time: 0.2               # s, timed swing only: lift-off to touchdown (chosen on the tuning set, README "Capture-point stepping")
  swing_height: 0.094          # × the leg length, timed swing only: the sole's rise at mid-swing (humanoid56: 0.076 m, twice lift_clearance)
  lift_polygon_scale: 0.7      # paper: lift when p_l leaves 70 % of the support polygon
  lift_clearance: 0.047         # × the leg length (humanoid56: 0.038 m): the sole rises straight up this far before it moves toward s_proj, or friction drags it along the floor; searched (as 0.03748 m; was 0.035 m)
  alpha: 0.56                   # eq. (4) CoM shift toward the support foot, × half the stance width (humanoid56: 0.050 m); searched (as 0.05015 m; was 0.047 m)
  lift_length_scale: 0.8      # paper: L = 80 % of the CoM-support foot distance while lifting
  landing_distance: 0.02       # paper: 2 cm to s_proj starts the landing
  land_on_ground: true         # landing: L = ‖r_G - support foot‖ (paper), but at least ‖r_G - s_des‖: with a bent support knee the paper's L leaves the foot above the ground; and the foot is aimed so that it meets the ground under s_proj, not short of it (straight at s_proj below the ground it came down up to 0.1 m short); measured: 119 / 106 of the tuning / held-out pushes against 116 / 101, 647 of the 720 compass pushes against 634 (weakest 100 N against 90 N)
  leg_use: 0.85                # the CoM height target while stepping lets both legs reach across the stride to s_des at this fraction of their length (paper: current height; ours must drop for a long step); searched (was 0.95): lower, the swing foot reaches the ground ahead of a CoM vaulting over the support leg
  lift_unloading: 1           # × m g (1: no limit): before the landing, the CoM height target (lowered for the stride, leg_use) takes at most this much of the weight off the support leg. Asked for at once, the lower height plans the support force down to half the weight, and a sole lifting from a falling hip barely rises before max_lift_time: the Booster T1's first forward step rose 9 mm. At 0.1 the T1 recovers forward pushes to 120 N (the sweep's largest) against 70 N, the H1 backward 100 N against 60 N, but the G1 loses pushes (167 / 264 against 176) and so does humanoid56 (628 / 720 against 647), so it is a value for robots' own gains, not the shipped one
  max_lift_time: 0.07         # ... or this long after lift-off (s), so a target that keeps moving with a strong push cannot hold the foot in the air; searched (0.07022, rounded; was 0.08)
  lift_time_from_clearance: false  # true: max_lift_time counts from the moment the sole clears lift_clearance, not from lift-off (a sole still below it after 3 × max_lift_time lands anyway). A heavy or weak-kneed robot's sole can be a few mm up when the lift times out; its landing is then aimed from there, along a line nearly level with the floor, and the foot skims the floor for up to 0.5 s chasing a target that runs ahead (the Apollo at 160 N forward, the T1 at 80 N). A robot's own gain: the T1 and the Apollo take it (T1 forward 100 N against 70 N, Apollo 165 N against 150 N), but the G1 loses forward (80 N against 110 N) and so does the Berkeley Humanoid (25 N against 35 N)
  landing_depth: 0              # × the leg length (0: off): the landing aims at least this far below the support sole. With a straight support leg s_proj lies on the ground and the foot comes down to it ever more slowly, hovering a few centimetres up: on the Unitree H1 a forward step took 0.46 s, during which the CoM fell 1 m/s sideways off the support foot. At 0.094 (twice lift_clearance) the H1 recovers forward pushes to 160 N against 40 N, but the G1 loses its backward steps (60 N against 110 N) and humanoid56 gains little (654 / 103 of the compass / held-out pushes against 647 / 106), so it is a value for the H1's own gains, not the shipped one (the T1 and the Apollo, on straight support legs too, take it in their descriptions: Apollo forward 150 N against 100 N)
  touchdown_depth: 0            # × the leg length (0: off): a landing sole within this height of the support sole's is aimed at least this far below it, so that the last of its way down is not left to the swing's PD loop closing on the ground ever more slowly, where when the sole touches is a matter of millimetres. humanoid56 with its sole box split in two boxes (8 contacts in place of 4) falls from 88 N forward where humanoid56 recovers 220 N; at 0.02 it recovers 176 N. A robot's own gain (mstep tune's touchdown_depth): on the tuning / held-out pushes of mstep tune, 0.02 gives humanoid56 122 / 125 against 120 / 124, the G1 103 / 95 against 101 / 93, the Berkeley Humanoid 83 / 90 against 84 / 87, the split sole 114 / 140 against 109 / 126; 0.01 gives humanoid56 117 / 134: small gains, within what a change of the value moves, so it is not the default
  max_landing_time: 0.45       # s: a landing still in the air after this plants the foot where it is (a sole over the support foot first moves out past its edge); the next step takes the rest; searched (0.4465, rounded; was 0.21)
  l0: 1.33                      # collision triangle half base, × the stance width (humanoid56: 0.24 m): sole half width + shank radius + margin; searched (as 0.24 m; was 0.2 m)
  ld: 0.96                      # collision triangle height, × the leg length (humanoid56: 0.77 m); searched (as 0.77 m; was 0.8 m)
  swing_clearance: 0.08         # × the sole length (humanoid56: 0.018 m; 0: off): with avoidance on, the swing foot goes round the support foot instead of through it, keeping this clear of its sole (behind, beside) and of its shank (in front, passing over the toes); the paper moves s_des only, which leaves the path crossing the support leg; searched (as 0.018 m; was off)
  max_step_length: 0.9          # s_des kept within this of the support foot, × the leg length (humanoid56: 0.72 m): leg reach; searched (as 0.7207 m; was 0.74 m)
  min_step_width: 1.2            # s_des at least this far from the support foot on the swing side, × the stance width (humanoid56: 0.22 m), unless clearly across it (a crossover): without it a forward push lands the foot on the midline and the next step crosses the legs; searched (as 0.22 m; was 0.15 m)
  crossover_depth: 0.53          # s_des this far across the support foot, × the stance width (humanoid56: 0.095 m), toward the other side, makes the step a crossover, which lands there; nearer, the foot lands min_step_width on its own side; searched (as 0.0945 m; was 0.11 m, half the stance width)
  crossover_hold: false         # a step that has become a crossover stays one until s_des is back on the swing foot's side of the support foot's centre; off, the choice is made anew each tick at crossover_depth, both ways, and s_des can flip from one side of the support foot to the other in mid-air. On the G1 pushed sideways it keeps the crossover (384-push compass 213 against 203, right 60 N against 50 N); on the T1 it loses sideways (60 N against 90 N to the left), so it is a robot's own gain, not the shipped one
  crossover_reach: 0.0          # a crossover's s_des is kept at most this far across the support foot's centre, × the stance width (0: no bound), so the crossed legs land within reach of the step that uncrosses them. On the G1 (1.0) sideways 70 N either way against 60 N, the same from 0.75 to 1.1; a robot's own gain, not the shipped one
  upright_leg_landing: false   # a foot without ankle roll (no joint below the knee rolls the sole; `mstep check` says "ankle roll: none") is landed at its standing offset across from the pelvis, where its leg stands upright in the frontal plane and the sole lies flat (not a crossover). The Unitree H1 pushed 70 N backward: its first step lands 6 cm outside that offset, the sole rolled 0.15 rad, which then loses the floor; with it the step lands flat and the push is recovered. Measured on the H1 (MuJoCo 4.2.0): the compass 273 of 480 against 267, backward 70 N against 60 N, but forward 180 N against 190 N and 135° 90 N against 100 N; held out (22.5° + k·45°, from 1.08 s and 1.22 s) 168 of 320 against 162, but 202.5° 60 N against 90 N. Not in the H1's description: a gain either way, with edges that move both ways
  crossover_swing_kp: 1000     # a crossover's swing foot goes the long way round the support foot, and must be fast about it (at 400, 70 N sideways is lost); searched
  crossover_swing_kd: 63       # = 2√kp
  trailing_foot: true          # while the CoM moves (> 0.1 m/s), the foot behind along its motion swings if the feet are more than half a sole length apart along it: after a step the paper's farther foot can be the one ahead, which the CoM is moving over, and lifting it leaves the CoM falling past the rear foot (false: the paper's farther foot)
  loose_foot_steps: false      # true: a foot off the ground (no contact, its sole above the other's by 1 cm) for loose_foot_time supports nothing: the support polygon is the other foot's, so a CoM beyond that sole is a reason to step, and the foot off the ground takes the step (not the foot of a step just landed, which may bounce). False: the paper's polygon of both feet. A robot's own gain, not the default: it makes the Berkeley Humanoid's steps recover, and on humanoid56 it moves single pushes at the envelope's edge (see the README)
  loose_foot_time: 0.05        # s off the ground before a foot counts as not supporting: as settle_time, the time a landing is given to settle
  side_step: false             # a target beside the stance, beyond a foot, is stepped to by that foot (a side step); the paper (false) swings the farther foot, which crosses over
  crossover_behind: true       # a crossover leaves the avoidance triangle by its rear edge and lands behind the support foot, so the swing foot passes behind the support heel, where there is room; in front (the paper's nearer edge, false) it passes between the support shank and toes, where the legs tangle
  settle_time: 0.05            # after touchdown, before deciding to step again (s); searched (was 0.15): against a strong push the next step must follow at once, or the CoM runs past the front foot before the rear foot lifts
  recovery_time: 0.7           # s: after a touchdown the postural balance keeps the angular priority; the hip strategy would fold the trunk of a robot still moving on spread feet; searched (0.6969, rounded; was 0.45)
