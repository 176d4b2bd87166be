#pragma once
/// @file Gains designed for the scenario's vehicle (library awquad::sim_design: links the SDP
/// solver, which the simulation core awquad::sim does not).
#include <optional>

#include "awquad/design/mraw_lmi.hpp"
#include "awquad/design/paper_lmis.hpp"
#include "awquad/design/regional_loop.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::sim {

/// With gain_design.source == Design: solves (21) and (40) for sc.vehicle and writes the
/// gains K_omega_i, K_a_i, K_w, K_abar into sc.controller.gains; returns the design report.
/// With Scenario: returns nothing and leaves sc unchanged. Throws std::runtime_error if the
/// design fails. Either way then resolve_mraw_gains(sc).
std::optional<design::GainDesignReport> resolve_gains(Scenario& sc);

/// The MRAW request of the scenario's cascaded controller (docs/antiwindup.md, "MRAW"): three
/// rate channels J_i omega_i' = tau_i (b = 1/J_i, u_max = the torque at hover of
/// control::cascade_limits) and the velocity channel v' = a (b = 1, u_max = g tan(tilt_max)),
/// regions and decays from [controller.params]. sc.controller_choice must be "cascaded".
design::MrawDesignRequest mraw_request(const Scenario& sc);

/// When the scenario flies the cascaded controller, some case has antiwindup = "mraw" and the
/// MRAW gains (controller.params.mraw_k_rate_1..3, mraw_k_vel) are not all given: solves the
/// MRAW LMI for mraw_request(sc) and writes the four gains into sc.controller_choice.params
/// (so the resolved scenario.toml repeats the run without the solver). Returns the design, or
/// nothing when none was needed. Designs are cached per request. Throws std::runtime_error if
/// the LMI gives no gain.
std::optional<design::MrawDesignResult> resolve_mraw_gains(Scenario& sc);

/// The regional anti-windup design's request for the scenario (docs/design.md, section 6):
/// its vehicle, the cascaded controller's gains when it flies `cascaded` (else the defaults),
/// its drag when enabled, its control period; the trim at speed_m_s [m/s] along W x, and the
/// gain synthesised (synthesise) or only the loop without it analysed.
design::QuadrotorRegionalRequest regional_design_request(const Scenario& sc, double speed_m_s,
                                                         bool synthesise);

}  // namespace awquad::sim
