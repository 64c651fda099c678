// The stand-off of an inactive hand from its contact point over a plan: how
// far off its face the IK puts it before its contact window opens and after it
// closes (plan_stage::ik).
#pragma once

#include "exemplar/common/demonstration.hpp"
#include "exemplar/planner/plan_pipeline.hpp"

namespace exemplar {

// Stand-off (m) of the hand of contact window `c` at plan time t, for a plan
// ending at t_end: 0 in the window; `approach_clearance_m` away from it,
// closed over `approach_time_s` along a quintic (C2: no acceleration step for
// the inverse dynamics to turn into a torque spike).
//
// Landing: where the time before the window allows (an approach starting at
// or after t = 0), the last `landing_distance_m` is crossed at
// `landing_speed_mps` after the quintic, which ends at that speed with no
// acceleration, and the final kEndBlend s slow it to rest. A face a few mm
// nearer than planned is then met at that speed, not at the 0.06-0.18 m/s the
// quintic still has 1-4 mm out (the contact's 800 N s/m damping made those
// 24-74 N spikes for 1-2 ms, over the force bound).
//
// Squeezed: the plan starts and ends at rest, so an approach that would begin
// before t = 0 (or a retreat that would end after t_end) is squeezed into the
// time there is, without the landing: the hand stands still at t = 0 as far
// off as that time allows (the quintic's distance shrinks with its time, so it
// is no faster than a full one: squeezing the full 6 cm into 0.27 s made
// l_shoulder_yaw need 6.0 rad/s, limit 5). With the approach cut off at t = 0
// instead, the first sample had the hand already moving and the firmware's PD
// velocity term at START exceeded waist_roll's 150 N m (a torque-limit fault).
// A landing squeezed in as well left an early window's hand 3.6-6 mm off the
// box at t = 0, and the simulator's first posture then started inside boxes
// placed off their expected place (the 200-object campaign, seed 1212: 14
// runs newly failed or refused, 8 mended). Retreats do not land. Under
// `approach_time_s / 4` of time the hand waits on its contact point.
double standoff(const DemoContact& c, double t, double t_end, const PlanOptions& o);

// s the landing takes (0 when landing_distance_m is 0).
double landing_time(const PlanOptions& o);

// 0 -> 1 at rest at both ends with no acceleration there (the quintic 10s^3 - 15s^4 + 6s^5).
double rest_to_rest(double s);

constexpr double kEndBlend = 0.04;  // s: the landing's speed to rest, at a constant deceleration

}  // namespace exemplar
