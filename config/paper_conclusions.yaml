# The paper's conclusions (Section 5) and the quantitative claims of its Section 4, each as a
# criterion computed from a study's results (rotorstudy.conclusions; results/tables/conclusions.csv).
# Validation only: nothing in the model is tuned to these, and an ensemble member is never chosen by them.
#
# claim:     the paper's words, short
# criterion: the name of the criterion in rotorstudy/conclusions/criteria.py, which states in words
#            what it computes; its other keys are that criterion's parameters
# Studies are named by role (the study config's `conclusions.roles` maps a role to one of its
# studies): norub_stiff_small (no rub, Group1, 1 um), norub_stiff_large (no rub, Group1, 10 um),
# norub_soft_small (no rub, Group2, 1 um), linrub_high / linrub_low (linear supports, rub k_c higher
# / lower), nlrub_r15_small, nlrub_r10_small, nlrub_r15_large, nlrub_r10_large (nonlinear supports
# and rub; speed ratio 1.5 / 1.0; bearing clearance 1 / 10 um).

settings:
  # rotor1 rpm below which a speed is in the "low-speed region": the paper's VC-dominated intervals end
  # at 7200-12000 rpm (Figs 10b, 14a, 16a, 16b); 12000 is the highest of them
  low_speed_rpm: 12000.0
  # rotor1 rpm above which a speed is in the "high-speed region": Fig 16a's Neimark-Sacker speed, the
  # lowest speed at which the paper puts the onset of high-speed quasi-periodic or chaotic motion
  high_speed_rpm: 21000.0
  # a difference of two shares of speeds counts only above this: 5 % of a region's speeds (the paper
  # reads its diagrams by eye; a few grid speeds either way is no finding)
  share_margin: 0.05
  # a difference of two resonance peaks' heights counts only above this relative size, and of their
  # speeds only above one grid step of the sweep
  amplitude_margin: 0.05
  # a VC line counts as "occurring" at a speed where it is at least this share of the unbalance line
  # at a recorded node (the paper's Figs 8-9 show VC lines of 10-100 % of the rotating frequency's)
  vc_ratio: 0.1
  # a region's share is undecided with fewer speeds than this
  min_speeds: 3
  # a figure's regime sequence holds where at least this share of its compared speeds is in the
  # paper's class (two in three, rounded down: the sequence's intervals, not single speeds, are the claim)
  agreement: 0.666
  # the resonance peak: the largest peak-to-peak below this rotor1 rpm (the calibration's
  # critical-speed range, config/engine.yaml calibration.critical_speeds.rpm_range)
  resonance_rpm_max: 30000.0
  # a Table 6-7 efficiency agrees within this many percentage points; a critical speed within this
  # relative error (the calibration's tolerance, config/engine.yaml calibration.tolerances)
  table_points: 10.0
  critical_speed_tolerance: 0.03
  # a route to chaos ends in chaos within this many grid speeds after the period doubling
  route_window: 4

claims:
  - id: "5.1"
    source: "Sec 5 (1)"
    claim: "VC vibration is easy to occur in the low-speed region, especially with larger bearing clearance and rubbing, and has a significant impact on stability"
    criterion: vc_low_speed
  - id: "5.2"
    source: "Sec 5 (2)"
    claim: "without rubbing, lower bearing (support) stiffness and lower bearing clearance give a more stable motion"
    criterion: no_rub_stability
  - id: "5.3"
    source: "Sec 5 (3)"
    claim: "a small oil-film thickness reduces vibration very well; after it, viscosity and film length matter; the film radius has a weak impact"
    criterion: sfd_design
  - id: "5.4"
    source: "Sec 5 (4)"
    claim: "period, quasi-periodic and chaotic motion occur with rubbing on both linear and nonlinear supports; period doubling and explosive bifurcation are the routes to chaos"
    criterion: rub_regimes_and_routes
  - id: "5.5"
    source: "Sec 5 (5)"
    claim: "rubbing on nonlinear supports excites more VC vibration at low speed and widens the chaotic speed range at high speed than on linear supports"
    criterion: nonlinear_against_linear_supports
  - id: "5.6"
    source: "Sec 5 (6)"
    claim: "with rubbing, the speed ratio has little influence on stability; smaller rub stiffness and smaller bearing clearance give better stability"
    criterion: rub_parameters
  - id: "4.1.3a"
    source: "Sec 4.1.3 (Fig 10a)"
    claim: "the first critical speed of rotor1 is 10800 rpm"
    criterion: critical_speed
    node: 5
  - id: "4.1.3b"
    source: "Sec 4.1.3 (Fig 11a)"
    claim: "the first critical speed of rotor2 is 10200 rpm"
    criterion: critical_speed
    node: 14
  - id: "T6.levels"
    source: "Table 6"
    claim: "rotor1's vibration reduction efficiencies of the four SFD parameter steps"
    criterion: sfd_levels
    table: table6
  - id: "T7.levels"
    source: "Table 7"
    claim: "rotor2's vibration reduction efficiencies of the four SFD parameter steps"
    criterion: sfd_levels
    table: table7
  - id: "T6.trends"
    source: "Table 6, Sec 4.1.3"
    claim: "rotor1: efficiency rises as the clearance falls and as viscosity, length and radius rise"
    criterion: sfd_trends
    table: table6
  - id: "T7.trends"
    source: "Table 7, Sec 4.1.3"
    claim: "rotor2: efficiency rises as the clearance falls and as viscosity, length and radius rise"
    criterion: sfd_trends
    table: table7
  - {id: "Fig10a", source: "Sec 4.1.2", claim: "Fig 10a's regime sequence", criterion: regime_sequence, figure: fig10a}
  - {id: "Fig10b", source: "Sec 4.1.2", claim: "Fig 10b's regime sequence", criterion: regime_sequence, figure: fig10b}
  - {id: "Fig10c", source: "Sec 4.1.2", claim: "Fig 10c's regime sequence", criterion: regime_sequence, figure: fig10c}
  - {id: "Fig11a", source: "Sec 4.1.2", claim: "Fig 11a's regime sequence", criterion: regime_sequence, figure: fig11a}
  - {id: "Fig11b", source: "Sec 4.1.2", claim: "Fig 11b's regime sequence", criterion: regime_sequence, figure: fig11b}
  - {id: "Fig11c", source: "Sec 4.1.2", claim: "Fig 11c's regime sequence", criterion: regime_sequence, figure: fig11c}
  - {id: "Fig14a", source: "Sec 4.2.1", claim: "Fig 14a's regime sequence", criterion: regime_sequence, figure: fig14a}
  - {id: "Fig15a", source: "Sec 4.2.1", claim: "Fig 15a's regime sequence", criterion: regime_sequence, figure: fig15a}
  - {id: "Fig16a", source: "Sec 4.2.2", claim: "Fig 16a's regime sequence", criterion: regime_sequence, figure: fig16a}
  - {id: "Fig16b", source: "Sec 4.2.2", claim: "Fig 16b's regime sequence", criterion: regime_sequence, figure: fig16b}
  - {id: "Fig17a", source: "Sec 4.2.2", claim: "Fig 17a's regime sequence", criterion: regime_sequence, figure: fig17a}
  - {id: "Fig17b", source: "Sec 4.2.2", claim: "Fig 17b's regime sequence", criterion: regime_sequence, figure: fig17b}
  - id: "Fig10c.vs.10a"
    source: "Sec 4.1.2 (Fig 10c)"
    claim: "with the lower support stiffness, period 1 occupies a longer speed range of rotor1"
    criterion: period_one_range
    node: 5
    more: norub_soft_small
    less: norub_stiff_small
  - id: "Fig14b.vs.14a"
    source: "Sec 4.2.1 (Fig 14b)"
    claim: "lower rub stiffness: rotor1's resonance peak rises and moves to lower speed"
    criterion: resonance_shift
    node: 5
    study: linrub_low
    reference: linrub_high
    height: higher
    speed: lower
  - id: "Fig15b.vs.15a"
    source: "Sec 4.2.1 (Fig 15b)"
    claim: "lower rub stiffness: rotor2's resonance peak rises and moves to lower speed"
    criterion: resonance_shift
    node: 14
    study: linrub_low
    reference: linrub_high
    height: higher
    speed: lower
  - id: "Fig14b.regimes"
    source: "Sec 4.2.1 (Fig 14b)"
    claim: "lower rub stiffness: more periodic and less chaotic motion of rotor1"
    criterion: more_periodic_less_chaotic
    node: 5
    study: linrub_low
    reference: linrub_high
  - id: "Fig16a.vs.10c"
    source: "Sec 4.2.2 (Fig 16a)"
    claim: "rubbing lowers rotor1's resonance peak and moves it to higher speed (a hardening spring)"
    criterion: resonance_shift
    node: 5
    study: nlrub_r15_small
    reference: norub_soft_small
    height: lower
    speed: higher
  - id: "Fig17a.vs.11c"
    source: "Sec 4.2.2 (Fig 17a)"
    claim: "rubbing raises rotor2's resonance peak and moves it to higher speed"
    criterion: resonance_shift
    node: 14
    study: nlrub_r15_small
    reference: norub_soft_small
    height: higher
    speed: higher
  - id: "Fig16a.vs.14a"
    source: "Sec 4.2.2 (Fig 16a)"
    claim: "nonlinear against linear supports with rubbing: a lower resonance peak of rotor1, more quasi-periodic motion at low speed, chaos earlier at high speed"
    criterion: supports_with_rub
    node: 5
  - id: "Fig17a.vs.15a"
    source: "Sec 4.2.2 (Fig 17a)"
    claim: "at high speed, rotor2 on nonlinear supports with rubbing is more stable than on linear supports"
    criterion: high_speed_stability
    node: 14
    study: nlrub_r15_small
    reference: linrub_high
