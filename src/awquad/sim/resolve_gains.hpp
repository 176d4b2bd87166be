#pragma once
/// @file Gains designed for the scenario's vehicle (library awquad::sim_design: links the SDP
/// solver, which the simulation core awquad::sim does not).
#include <optional>

#include "awquad/design/paper_lmis.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::sim {

/// With gain_design.source == Design: solves (21) and (40) for sc.vehicle and writes the
/// gains K_omega_i, K_a_i, K_w, K_abar into sc.controller.gains; returns the design report.
/// With Scenario: returns nothing and leaves sc unchanged. Throws std::runtime_error if the
/// design fails.
std::optional<design::GainDesignReport> resolve_gains(Scenario& sc);

}  // namespace awquad::sim
